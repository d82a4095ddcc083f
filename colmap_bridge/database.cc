#include "colmap_bridge/database.h"

#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <set>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "util/error.h"

namespace sceneglue {
namespace {

// COLMAP 3.8's CREATE statements (database.cc), column for column.
constexpr const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, model INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB, prior_focal_length INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, name TEXT NOT NULL UNIQUE, camera_id INTEGER NOT NULL, prior_qw REAL, prior_qx REAL, prior_qy REAL, prior_qz REAL, prior_tx REAL, prior_ty REAL, prior_tz REAL, CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647), FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));
CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);
CREATE TABLE IF NOT EXISTS keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS descriptors (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB);
CREATE TABLE IF NOT EXISTS two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL, F BLOB, E BLOB, H BLOB, qvec BLOB, tvec BLOB);
)SQL";

constexpr const char* kTables[] = {"cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries"};
// Tables only newer COLMAP versions create.
constexpr const char* kNewerTables[] = {"pose_priors", "rigs", "rig_sensors", "frames", "frame_data"};

// Owns a prepared statement; binds and reads with 1-based / 0-based indices as SQLite does.
class Statement {
 public:
  Statement(sqlite3* db, sqlite3_stmt* stmt, std::string context) : db_(db), stmt_(stmt), context_(std::move(context)) {}
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;

  Statement& Bind(int i, int64_t v) { return Check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& Bind(int i, double v) { return Check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& BindBlob(int i, const void* data, size_t bytes) {
    return Check(sqlite3_bind_blob(stmt_, i, bytes == 0 ? "" : data, static_cast<int>(bytes), SQLITE_TRANSIENT));
  }
  Statement& BindNull(int i) { return Check(sqlite3_bind_null(stmt_, i)); }
  // True while a row is available.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    SG_THROW(context_, ": ", sqlite3_errmsg(db_));
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const unsigned char* text = sqlite3_column_text(stmt_, col);
    return text ? reinterpret_cast<const char*>(text) : "";
  }
  template <typename T>
  std::vector<T> Blob(int col) const {
    const int bytes = sqlite3_column_bytes(stmt_, col);
    const void* data = sqlite3_column_blob(stmt_, col);
    SG_CHECK(bytes % sizeof(T) == 0, context_, ": blob of ", bytes, " bytes is not a multiple of ", sizeof(T));
    std::vector<T> out(bytes / sizeof(T));
    if (bytes > 0) std::memcpy(out.data(), data, bytes);
    return out;
  }

 private:
  Statement& Check(int rc) {
    SG_CHECK(rc == SQLITE_OK, context_, ": ", sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  std::string context_;
};

std::vector<uint32_t> FlattenMatches(const std::vector<FeatureMatch>& matches, bool swap) {
  std::vector<uint32_t> flat;
  flat.reserve(2 * matches.size());
  for (const auto& [a, b] : matches) {
    flat.push_back(swap ? b : a);
    flat.push_back(swap ? a : b);
  }
  return flat;
}

std::vector<FeatureMatch> UnflattenMatches(const std::vector<uint32_t>& flat, bool swap, const std::string& context) {
  SG_CHECK(flat.size() % 2 == 0, context, ": match blob holds ", flat.size(), " values, not pairs");
  std::vector<FeatureMatch> matches(flat.size() / 2);
  for (size_t i = 0; i < matches.size(); ++i) {
    matches[i] = swap ? FeatureMatch{flat[2 * i + 1], flat[2 * i]} : FeatureMatch{flat[2 * i], flat[2 * i + 1]};
  }
  return matches;
}

// Row-major 3x3 as COLMAP stores it (Eigen is column-major by default).
std::vector<double> MatrixToBlob(const Eigen::Matrix3d& m) {
  std::vector<double> out(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
  return out;
}

Eigen::Matrix3d MatrixFromBlob(const std::vector<double>& blob) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();  // 0-byte blobs (no inliers) read as zeros
  if (blob.size() != 9) return m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = blob[3 * r + c];
  return m;
}

// The geometry of (2, 1) from that of (1, 2).
TwoViewGeometry InvertGeometry(const TwoViewGeometry& g) {
  TwoViewGeometry inverted = g;
  for (auto& [a, b] : inverted.inlier_matches) std::swap(a, b);
  inverted.F = g.F.transpose();
  inverted.E = g.E.transpose();
  const double det = g.H.determinant();
  inverted.H = std::abs(det) > 0 ? Eigen::Matrix3d(g.H.inverse()) : Eigen::Matrix3d::Zero();
  const Eigen::Quaterniond q(g.qvec[0], g.qvec[1], g.qvec[2], g.qvec[3]);
  if (q.norm() > 0) {
    const Eigen::Quaterniond q_inv = q.normalized().conjugate();
    inverted.qvec = Eigen::Vector4d(q_inv.w(), q_inv.x(), q_inv.y(), q_inv.z());
    inverted.tvec = -(q_inv * g.tvec);
  }
  return inverted;
}

}  // namespace

ImagePairId PairIdFromImageIds(uint32_t image_id1, uint32_t image_id2) {
  SG_CHECK(image_id1 < kMaxNumImages && image_id2 < kMaxNumImages, "image ids ", image_id1, ", ", image_id2,
           " exceed COLMAP's limit ", kMaxNumImages);
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return static_cast<ImagePairId>(image_id1) * kMaxNumImages + image_id2;
}

std::pair<uint32_t, uint32_t> ImageIdsFromPairId(ImagePairId pair_id) {
  const uint32_t image_id2 = static_cast<uint32_t>(pair_id % kMaxNumImages);
  const uint32_t image_id1 = static_cast<uint32_t>((pair_id - image_id2) / kMaxNumImages);
  return {image_id1, image_id2};
}

ColmapDatabase::ColmapDatabase(const std::string& path) : path_(path) {
  const int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    SG_THROW(Context(), ": cannot open: ", message);
  }
  try {
    Execute("PRAGMA foreign_keys = ON;");
    CheckOrCreateSchema();
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

ColmapDatabase::~ColmapDatabase() { sqlite3_close(db_); }

void ColmapDatabase::Execute(const std::string& sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message ? message : "unknown error";
    sqlite3_free(message);
    SG_THROW(Context(), ": ", text);
  }
}

sqlite3_stmt* ColmapDatabase::Prepare(const std::string& sql) const {
  sqlite3_stmt* stmt = nullptr;
  SG_CHECK(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK, Context(), ": ", sqlite3_errmsg(db_));
  return stmt;
}

#define SG_STATEMENT(name, sql) Statement name(db_, Prepare(sql), Context())

void ColmapDatabase::CheckOrCreateSchema() {
  std::set<std::string> tables;
  {
    sqlite3_stmt* raw = nullptr;
    // The first read of a non-SQLite file fails here with "file is not a database".
    if (sqlite3_prepare_v2(db_, "SELECT name FROM sqlite_master WHERE type='table';", -1, &raw, nullptr) != SQLITE_OK) {
      SG_THROW(Context(), ": not a COLMAP database (", sqlite3_errmsg(db_), ")");
    }
    Statement stmt(db_, raw, Context());
    while (stmt.Step()) tables.insert(stmt.Text(0));
  }
  for (const char* newer : kNewerTables) {
    SG_CHECK(!tables.count(newer), Context(), ": written by COLMAP >= 3.10 (has table '", newer,
             "'); this build writes the COLMAP 3.8 schema, which 3.8 must read back. Use a database created by "
             "COLMAP 3.8 or by sceneglue");
  }
  tables.erase("sqlite_sequence");
  if (!tables.empty()) {
    for (const char* table : kTables) {
      SG_CHECK(tables.count(table), Context(), ": not a COLMAP database (no table '", table, "')");
    }
    SG_STATEMENT(columns, "PRAGMA table_info(images);");
    bool has_prior = false;
    while (columns.Step()) has_prior = has_prior || columns.Text(1) == "prior_qw";
    SG_CHECK(has_prior, Context(), ": images table lacks prior_qw (COLMAP >= 3.10 schema); 3.8 schema expected");
  }
  Execute(kSchema);
}

ColmapDatabase::Transaction::Transaction(ColmapDatabase& database) : database_(database) {
  database_.Execute("BEGIN TRANSACTION;");
}

ColmapDatabase::Transaction::~Transaction() {
  if (open_) sqlite3_exec(database_.db_, "ROLLBACK;", nullptr, nullptr, nullptr);
}

void ColmapDatabase::Transaction::Commit() {
  database_.Execute("COMMIT;");
  open_ = false;
}

uint32_t ColmapDatabase::AddCamera(const Camera& camera) {
  camera.Check(Context() + " camera " + std::to_string(camera.camera_id));
  if (camera.camera_id != 0) {
    SG_STATEMENT(existing, "SELECT model, width, height, params, prior_focal_length FROM cameras WHERE camera_id = ?;");
    existing.Bind(1, static_cast<int64_t>(camera.camera_id));
    if (existing.Step()) {
      Camera stored;
      stored.model_id = static_cast<int>(existing.Int(0));
      stored.width = existing.Int(1);
      stored.height = existing.Int(2);
      stored.params = existing.Blob<double>(3);
      stored.prior_focal_length = existing.Int(4) != 0;
      SG_CHECK(stored == camera, Context(), ": camera ", camera.camera_id, " exists with other parameters");
      return camera.camera_id;
    }
  }
  SG_STATEMENT(insert, "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) VALUES(?, ?, ?, ?, ?, ?);");
  if (camera.camera_id == 0) insert.BindNull(1); else insert.Bind(1, static_cast<int64_t>(camera.camera_id));
  insert.Bind(2, static_cast<int64_t>(camera.model_id))
      .Bind(3, static_cast<int64_t>(camera.width))
      .Bind(4, static_cast<int64_t>(camera.height))
      .BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double))
      .Bind(6, static_cast<int64_t>(camera.prior_focal_length));
  insert.Step();
  return static_cast<uint32_t>(sqlite3_last_insert_rowid(db_));
}

std::vector<Camera> ColmapDatabase::ReadCameras() const {
  SG_STATEMENT(stmt, "SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras ORDER BY camera_id;");
  std::vector<Camera> cameras;
  while (stmt.Step()) {
    Camera camera;
    camera.camera_id = static_cast<uint32_t>(stmt.Int(0));
    camera.model_id = static_cast<int>(stmt.Int(1));
    camera.width = stmt.Int(2);
    camera.height = stmt.Int(3);
    camera.params = stmt.Blob<double>(4);
    camera.prior_focal_length = stmt.Int(5) != 0;
    camera.Check(Context() + " camera " + std::to_string(camera.camera_id));
    cameras.push_back(camera);
  }
  return cameras;
}

uint32_t ColmapDatabase::AddImage(const std::string& name, uint32_t camera_id, uint32_t image_id) {
  SG_CHECK(!name.empty(), Context(), ": empty image name");
  if (const auto existing = FindImage(name)) {
    SG_CHECK(existing->camera_id == camera_id, Context(), ": image ", name, " exists with camera ", existing->camera_id,
             ", not ", camera_id);
    SG_CHECK(image_id == 0 || existing->image_id == image_id, Context(), ": image ", name, " exists with id ",
             existing->image_id, ", not ", image_id);
    return existing->image_id;
  }
  SG_STATEMENT(insert, "INSERT INTO images(image_id, name, camera_id) VALUES(?, ?, ?);");
  if (image_id == 0) insert.BindNull(1); else insert.Bind(1, static_cast<int64_t>(image_id));
  insert.Bind(2, name).Bind(3, static_cast<int64_t>(camera_id));
  insert.Step();
  return static_cast<uint32_t>(sqlite3_last_insert_rowid(db_));
}

std::vector<DatabaseImage> ColmapDatabase::ReadImages() const {
  SG_STATEMENT(stmt, "SELECT image_id, name, camera_id FROM images ORDER BY image_id;");
  std::vector<DatabaseImage> images;
  while (stmt.Step()) {
    images.push_back({static_cast<uint32_t>(stmt.Int(0)), stmt.Text(1), static_cast<uint32_t>(stmt.Int(2))});
  }
  return images;
}

std::optional<DatabaseImage> ColmapDatabase::FindImage(const std::string& name) const {
  SG_STATEMENT(stmt, "SELECT image_id, name, camera_id FROM images WHERE name = ?;");
  stmt.Bind(1, name);
  if (!stmt.Step()) return std::nullopt;
  return DatabaseImage{static_cast<uint32_t>(stmt.Int(0)), stmt.Text(1), static_cast<uint32_t>(stmt.Int(2))};
}

void ColmapDatabase::WriteKeypoints(uint32_t image_id, const KeypointBlob& keypoints, bool overwrite) {
  SG_CHECK(keypoints.cols == 2 || keypoints.cols == 4 || keypoints.cols == 6, Context(), ": image ", image_id,
           ": keypoints need 2, 4 or 6 columns, got ", keypoints.cols);
  SG_CHECK(keypoints.data.size() % keypoints.cols == 0, Context(), ": image ", image_id, ": keypoint data size ",
           keypoints.data.size(), " is not a multiple of ", keypoints.cols);
  if (const auto stored = ReadKeypoints(image_id)) {
    if (stored->cols == keypoints.cols && stored->data == keypoints.data) return;
    SG_CHECK(overwrite, Context(), ": image ", image_id, " already has ", stored->Size(),
             " different keypoints (keypoints are never silently replaced)");
  }
  SG_STATEMENT(insert, "INSERT OR REPLACE INTO keypoints(image_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  insert.Bind(1, static_cast<int64_t>(image_id))
      .Bind(2, static_cast<int64_t>(keypoints.Size()))
      .Bind(3, static_cast<int64_t>(keypoints.cols))
      .BindBlob(4, keypoints.data.data(), keypoints.data.size() * sizeof(float));
  insert.Step();
}

std::optional<KeypointBlob> ColmapDatabase::ReadKeypoints(uint32_t image_id) const {
  SG_STATEMENT(stmt, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(image_id));
  if (!stmt.Step()) return std::nullopt;
  KeypointBlob blob;
  blob.cols = static_cast<uint32_t>(stmt.Int(1));
  blob.data = stmt.Blob<float>(2);
  SG_CHECK(blob.data.size() == static_cast<size_t>(stmt.Int(0)) * blob.cols, Context(), ": image ", image_id,
           ": keypoint blob size does not match rows x cols");
  return blob;
}

std::optional<std::vector<uint8_t>> ColmapDatabase::ReadDescriptors(uint32_t image_id, uint32_t* cols) const {
  SG_STATEMENT(stmt, "SELECT rows, cols, data FROM descriptors WHERE image_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(image_id));
  if (!stmt.Step()) return std::nullopt;
  std::vector<uint8_t> data = stmt.Blob<uint8_t>(2);
  SG_CHECK(data.size() == static_cast<size_t>(stmt.Int(0) * stmt.Int(1)), Context(), ": image ", image_id,
           ": descriptor blob size does not match rows x cols");
  if (cols) *cols = static_cast<uint32_t>(stmt.Int(1));
  return data;
}

void ColmapDatabase::WriteDescriptors(uint32_t image_id, const std::vector<uint8_t>& descriptors, uint32_t cols) {
  SG_CHECK(cols > 0 && descriptors.size() % cols == 0, Context(), ": image ", image_id, ": descriptor size ",
           descriptors.size(), " is not a multiple of ", cols);
  SG_STATEMENT(insert, "INSERT OR REPLACE INTO descriptors(image_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  insert.Bind(1, static_cast<int64_t>(image_id))
      .Bind(2, static_cast<int64_t>(descriptors.size() / cols))
      .Bind(3, static_cast<int64_t>(cols))
      .BindBlob(4, descriptors.data(), descriptors.size());
  insert.Step();
}

void ColmapDatabase::WriteMatches(uint32_t image_id1, uint32_t image_id2, const std::vector<FeatureMatch>& matches,
                                  bool overwrite) {
  SG_CHECK(image_id1 != image_id2, Context(), ": matches of image ", image_id1, " with itself");
  if (const auto stored = ReadMatches(image_id1, image_id2)) {
    if (*stored == matches) return;
    SG_CHECK(overwrite, Context(), ": pair (", image_id1, ", ", image_id2, ") already has ", stored->size(),
             " different matches (use overwrite to replace them)");
  }
  const std::vector<uint32_t> flat = FlattenMatches(matches, PairIdSwapsImages(image_id1, image_id2));
  SG_STATEMENT(insert, "INSERT OR REPLACE INTO matches(pair_id, rows, cols, data) VALUES(?, ?, 2, ?);");
  insert.Bind(1, static_cast<int64_t>(PairIdFromImageIds(image_id1, image_id2)))
      .Bind(2, static_cast<int64_t>(matches.size()))
      .BindBlob(3, flat.data(), flat.size() * sizeof(uint32_t));
  insert.Step();
}

std::optional<std::vector<FeatureMatch>> ColmapDatabase::ReadMatches(uint32_t image_id1, uint32_t image_id2) const {
  SG_STATEMENT(stmt, "SELECT data FROM matches WHERE pair_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(PairIdFromImageIds(image_id1, image_id2)));
  if (!stmt.Step()) return std::nullopt;
  return UnflattenMatches(stmt.Blob<uint32_t>(0), PairIdSwapsImages(image_id1, image_id2), Context());
}

std::vector<ImagePairId> ColmapDatabase::ReadMatchPairIds() const {
  SG_STATEMENT(stmt, "SELECT pair_id FROM matches ORDER BY pair_id;");
  std::vector<ImagePairId> ids;
  while (stmt.Step()) ids.push_back(static_cast<ImagePairId>(stmt.Int(0)));
  return ids;
}

void ColmapDatabase::WriteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2, const TwoViewGeometry& geometry,
                                          bool overwrite) {
  SG_CHECK(image_id1 != image_id2, Context(), ": two-view geometry of image ", image_id1, " with itself");
  if (const auto stored = overwrite ? std::nullopt : ReadTwoViewGeometry(image_id1, image_id2)) {
    SG_CHECK(stored->inlier_matches == geometry.inlier_matches && stored->config == geometry.config, Context(),
             ": pair (", image_id1, ", ", image_id2, ") already has a different two-view geometry");
    return;
  }
  const TwoViewGeometry g = PairIdSwapsImages(image_id1, image_id2) ? InvertGeometry(geometry) : geometry;
  const std::vector<uint32_t> flat = FlattenMatches(g.inlier_matches, false);
  const bool empty = g.inlier_matches.empty();  // COLMAP writes empty matrices with no inliers
  const std::vector<double> F = empty ? std::vector<double>{} : MatrixToBlob(g.F);
  const std::vector<double> E = empty ? std::vector<double>{} : MatrixToBlob(g.E);
  const std::vector<double> H = empty ? std::vector<double>{} : MatrixToBlob(g.H);
  const std::vector<double> q = empty ? std::vector<double>{} : std::vector<double>(g.qvec.data(), g.qvec.data() + 4);
  const std::vector<double> t = empty ? std::vector<double>{} : std::vector<double>(g.tvec.data(), g.tvec.data() + 3);
  SG_STATEMENT(insert,
               "INSERT OR REPLACE INTO two_view_geometries(pair_id, rows, cols, data, config, F, E, H, qvec, tvec) "
               "VALUES(?, ?, 2, ?, ?, ?, ?, ?, ?, ?);");
  insert.Bind(1, static_cast<int64_t>(PairIdFromImageIds(image_id1, image_id2)))
      .Bind(2, static_cast<int64_t>(g.inlier_matches.size()))
      .BindBlob(3, flat.data(), flat.size() * sizeof(uint32_t))
      .Bind(4, static_cast<int64_t>(g.config))
      .BindBlob(5, F.data(), F.size() * sizeof(double))
      .BindBlob(6, E.data(), E.size() * sizeof(double))
      .BindBlob(7, H.data(), H.size() * sizeof(double))
      .BindBlob(8, q.data(), q.size() * sizeof(double))
      .BindBlob(9, t.data(), t.size() * sizeof(double));
  insert.Step();
}

std::optional<TwoViewGeometry> ColmapDatabase::ReadTwoViewGeometry(uint32_t image_id1, uint32_t image_id2) const {
  SG_STATEMENT(stmt, "SELECT data, config, F, E, H, qvec, tvec FROM two_view_geometries WHERE pair_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(PairIdFromImageIds(image_id1, image_id2)));
  if (!stmt.Step()) return std::nullopt;
  TwoViewGeometry g;
  g.inlier_matches = UnflattenMatches(stmt.Blob<uint32_t>(0), false, Context());
  g.config = static_cast<TwoViewConfig>(stmt.Int(1));
  g.F = MatrixFromBlob(stmt.Blob<double>(2));
  g.E = MatrixFromBlob(stmt.Blob<double>(3));
  g.H = MatrixFromBlob(stmt.Blob<double>(4));
  const std::vector<double> q = stmt.Blob<double>(5), t = stmt.Blob<double>(6);
  if (q.size() == 4) g.qvec = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  if (t.size() == 3) g.tvec = Eigen::Vector3d(t[0], t[1], t[2]);
  return PairIdSwapsImages(image_id1, image_id2) ? InvertGeometry(g) : g;
}

std::vector<ImagePairId> ColmapDatabase::ReadTwoViewGeometryPairIds() const {
  SG_STATEMENT(stmt, "SELECT pair_id FROM two_view_geometries ORDER BY pair_id;");
  std::vector<ImagePairId> ids;
  while (stmt.Step()) ids.push_back(static_cast<ImagePairId>(stmt.Int(0)));
  return ids;
}

void ColmapDatabase::DeleteTwoViewGeometries() { Execute("DELETE FROM two_view_geometries;"); }

void ColmapDatabase::DeleteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2) {
  SG_STATEMENT(stmt, "DELETE FROM two_view_geometries WHERE pair_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(PairIdFromImageIds(image_id1, image_id2)));
  stmt.Step();
}

size_t ColmapDatabase::NumRows(const std::string& table) const {
  bool known = false;
  for (const char* t : kTables) known = known || table == t;
  SG_CHECK(known, Context(), ": no table '", table, "'");
  SG_STATEMENT(stmt, "SELECT COUNT(*) FROM " + table + ";");
  stmt.Step();
  return static_cast<size_t>(stmt.Int(0));
}

}  // namespace sceneglue
