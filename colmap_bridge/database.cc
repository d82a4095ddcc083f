#include "colmap_bridge/database.h"

#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <set>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "colmap_bridge/sqlite_statement.h"
#include "util/error.h"

namespace sceneglue {
namespace {

using internal::Statement;

// How long a locked database is waited for before an error says it is locked.
constexpr int kBusyTimeoutMs = 30000;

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

ColmapDatabase::ColmapDatabase(const std::string& path, const DatabaseFormat& create_format) : path_(path) {
  const int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    SG_THROW(Context(), ": cannot open: ", message);
  }
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
  try {
    Execute("PRAGMA foreign_keys = ON;");
    CheckOrCreateSchema(create_format);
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

void ColmapDatabase::CheckOrCreateSchema(const DatabaseFormat& create_format) {
  TableColumns tables;
  {
    sqlite3_stmt* raw = nullptr;
    // The first read of a non-SQLite file fails here with "file is not a database".
    const int rc = sqlite3_prepare_v2(db_, "SELECT name FROM sqlite_master WHERE type='table';", -1, &raw, nullptr);
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) {
      SG_THROW(Context(), ": the database is locked by another process (waited ", kBusyTimeoutMs / 1000, " s)");
    }
    if (rc != SQLITE_OK) SG_THROW(Context(), ": not a COLMAP database (", sqlite3_errmsg(db_), ")");
    Statement stmt(db_, raw, Context());
    while (stmt.Step()) tables[stmt.Text(0)];
  }
  for (auto& [table, columns] : tables) {
    Statement info(db_, Prepare("PRAGMA table_info(" + table + ");"), Context());
    while (info.Step()) columns.insert(info.Text(1));
  }
  tables.erase("sqlite_sequence");
  tables.erase(kUnrefinedKeypointsTable);  // ours (SaveKeypointsOnce), not part of any layout
  {
    Statement version(db_, Prepare("PRAGMA user_version;"), Context());
    version.Step();
    user_version_ = version.Int(0);
  }
  if (tables.empty()) {
    // A new database: the requested layout, COLMAP's user_version for it.
    layout_ = create_format.layout;
    Transaction transaction(*this);
    Execute(LayoutSchema(layout_));
    Execute("PRAGMA user_version = " + std::to_string(create_format.user_version) + ";");
    transaction.Commit();
    user_version_ = create_format.user_version;
    return;
  }
  layout_ = DetectDatabaseLayout(tables, path_);
  two_view_extra_columns_ = tables["two_view_geometries"].count("camera1") > 0;
  // Existing files are never altered: no statement runs on their schema.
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
  SG_CHECK(!LayoutIsColmap38(layout_) || camera.model_id <= kLastColmap38CameraModelId, Context(), ": camera model ",
           camera.Model().name, " is newer than COLMAP 3.8, whose database this is");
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
  SG_STATEMENT(
      insert,
      "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) VALUES(?, ?, ?, ?, ?, ?);");
  if (camera.camera_id == 0)
    insert.BindNull(1);
  else
    insert.Bind(1, static_cast<int64_t>(camera.camera_id));
  insert.Bind(2, static_cast<int64_t>(camera.model_id))
      .Bind(3, static_cast<int64_t>(camera.width))
      .Bind(4, static_cast<int64_t>(camera.height))
      .BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double))
      .Bind(6, static_cast<int64_t>(camera.prior_focal_length));
  insert.Step();
  return static_cast<uint32_t>(sqlite3_last_insert_rowid(db_));
}

std::vector<Camera> ColmapDatabase::ReadCameras() const {
  SG_STATEMENT(stmt,
               "SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras ORDER BY camera_id;");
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
  if (image_id == 0)
    insert.BindNull(1);
  else
    insert.Bind(1, static_cast<int64_t>(image_id));
  insert.Bind(2, name).Bind(3, static_cast<int64_t>(camera_id));
  insert.Step();
  const uint32_t id = static_cast<uint32_t>(sqlite3_last_insert_rowid(db_));
  if (LayoutHasFrames(layout_)) AddTrivialFrame(id, camera_id);
  return id;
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

std::vector<uint32_t> ColmapDatabase::ImageIdsWithKeypoints() const {
  SG_STATEMENT(stmt, "SELECT image_id FROM keypoints ORDER BY image_id;");
  std::vector<uint32_t> ids;
  while (stmt.Step()) ids.push_back(static_cast<uint32_t>(stmt.Int(0)));
  return ids;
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

std::optional<int> ColmapDatabase::ReadDescriptorType(uint32_t image_id) const {
  const bool typed = layout_ == DatabaseLayout::kColmap4;
  SG_STATEMENT(stmt, typed ? "SELECT type FROM descriptors WHERE image_id = ?;"
                           : "SELECT 0 FROM descriptors WHERE image_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(image_id));
  if (!stmt.Step()) return std::nullopt;
  return static_cast<int>(stmt.Int(0));
}

size_t ColmapDatabase::NumRows(const std::string& table) const {
  SG_STATEMENT(exists, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?;");
  exists.Bind(1, table);
  exists.Step();
  SG_CHECK(exists.Int(0) == 1, Context(), ": no table '", table, "'");
  SG_STATEMENT(stmt, "SELECT COUNT(*) FROM " + table + ";");
  stmt.Step();
  return static_cast<size_t>(stmt.Int(0));
}

}  // namespace sceneglue
