// ColmapDatabase: the matches and two_view_geometries tables.
#include <sqlite3.h>

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "colmap_bridge/database.h"
#include "colmap_bridge/sqlite_statement.h"
#include "util/error.h"

namespace sceneglue {
namespace {

using internal::Statement;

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

std::map<ImagePairId, size_t> ColmapDatabase::ReadMatchCounts() const {
  SG_STATEMENT(stmt, "SELECT pair_id, rows FROM matches;");
  std::map<ImagePairId, size_t> counts;
  while (stmt.Step()) counts[static_cast<ImagePairId>(stmt.Int(0))] = static_cast<size_t>(stmt.Int(1));
  return counts;
}

std::map<ImagePairId, size_t> ColmapDatabase::ReadInlierCounts() const {
  SG_STATEMENT(stmt, "SELECT pair_id, rows FROM two_view_geometries;");
  std::map<ImagePairId, size_t> counts;
  while (stmt.Step()) counts[static_cast<ImagePairId>(stmt.Int(0))] = static_cast<size_t>(stmt.Int(1));
  return counts;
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
  const bool pose_unset = g.qvec == Eigen::Vector4d(1, 0, 0, 0) && g.tvec.isZero();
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
      .Bind(4, static_cast<int64_t>(g.config));
  if (layout_ == DatabaseLayout::kColmap4) {
    // 4.x: an unset matrix or pose is NULL (zero matrices / identity pose in older layouts).
    auto bind_matrix = [&](int column, const Eigen::Matrix3d& m, const std::vector<double>& blob) {
      if (empty || m.isZero())
        insert.BindNull(column);
      else
        insert.BindBlob(column, blob.data(), blob.size() * sizeof(double));
    };
    bind_matrix(5, g.F, F);
    bind_matrix(6, g.E, E);
    bind_matrix(7, g.H, H);
    if (empty || pose_unset) {
      insert.BindNull(8).BindNull(9);
    } else {
      insert.BindBlob(8, q.data(), q.size() * sizeof(double)).BindBlob(9, t.data(), t.size() * sizeof(double));
    }
  } else {
    insert.BindBlob(5, F.data(), F.size() * sizeof(double))
        .BindBlob(6, E.data(), E.size() * sizeof(double))
        .BindBlob(7, H.data(), H.size() * sizeof(double))
        .BindBlob(8, q.data(), q.size() * sizeof(double))
        .BindBlob(9, t.data(), t.size() * sizeof(double));
  }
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

void ColmapDatabase::DeleteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2) {
  SG_STATEMENT(stmt, "DELETE FROM two_view_geometries WHERE pair_id = ?;");
  stmt.Bind(1, static_cast<int64_t>(PairIdFromImageIds(image_id1, image_id2)));
  stmt.Step();
}

}  // namespace sceneglue
