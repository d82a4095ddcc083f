#include "training/real_pair_labels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>

#include "eval/homography_ground_truth.h"
#include "features/keypoint_budget.h"
#include "scene/pixel_convention.h"
#include "scene/pixel_depth_index.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Keypoint positions of features and points2D agree to this (pixels) after
// the convention change; more means the files do not belong together.
constexpr double kPoint2DTolerancePx = 1e-2;
constexpr double kMinCameraDepth = 1e-6;  // points closer than this (or behind) do not project

// What one image knows about its keypoints' depths.
struct ViewGeometry {
  const RealPairView* view = nullptr;
  double px_per_canonical = 1.0;  // image pixels per canonical pixel
  double width = 0, height = 0;
  Rigid3d world_from_cam;
  std::vector<double> triangulated_depth;  // per keypoint, NaN when none usable
  double min_depth = 0, max_depth = 0;     // over usable triangulated keypoints and depth_image observations
  PixelDepthIndex depths{1.0};             // both, by pixel (project convention)
};

// The 3D point of keypoint i (none for top-up keypoints past the points2D).
uint64_t PointId(const RealPairView& view, int i) {
  const auto& ids = view.image->point3D_ids;
  return static_cast<size_t>(i) < ids.size() ? ids[i] : kInvalidPoint3DId;
}

bool UsablePoint(const Reconstruction& model, uint64_t id, const RealPairLabelOptions& o, Eigen::Vector3d* xyz) {
  if (id == kInvalidPoint3DId) return false;
  const auto it = model.points3D.find(id);
  if (it == model.points3D.end()) return false;
  if (it->second.error > o.max_point_error_px) return false;
  *xyz = it->second.xyz;
  return true;
}

Eigen::Vector2d KeypointAt(const ImageFeatures& f, int i) {
  return {f.keypoints[2 * static_cast<size_t>(i)], f.keypoints[2 * static_cast<size_t>(i) + 1]};
}

ViewGeometry MakeViewGeometry(const Reconstruction& model, const RealPairView& view, const RealPairLabelOptions& o) {
  ViewGeometry g;
  g.view = &view;
  g.width = static_cast<double>(view.camera->width);
  g.height = static_cast<double>(view.camera->height);
  g.px_per_canonical = std::max(g.width, g.height) / o.canonical_long_side;
  g.world_from_cam = view.image->cam_from_world.Inverse();
  const size_t n = view.features->Size();
  g.triangulated_depth.assign(n, std::numeric_limits<double>::quiet_NaN());
  g.min_depth = std::numeric_limits<double>::infinity();
  g.max_depth = 0;
  g.depths = PixelDepthIndex(o.depth_neighbour_radius_px * g.px_per_canonical);
  auto add = [&](const Eigen::Vector2d& pixel, double depth) {
    g.depths.Add(pixel, depth);
    g.min_depth = std::min(g.min_depth, depth);
    g.max_depth = std::max(g.max_depth, depth);
  };
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d xyz;
    if (!UsablePoint(model, PointId(view, static_cast<int>(i)), o, &xyz)) continue;
    const double depth = (view.image->cam_from_world * xyz).z();
    if (depth <= kMinCameraDepth) continue;
    g.triangulated_depth[i] = depth;
    add(KeypointAt(*view.features, static_cast<int>(i)), depth);
  }
  if (view.depth_image) {
    for (size_t k = 0; k < view.depth_image->point3D_ids.size(); ++k) {
      Eigen::Vector3d xyz;
      if (!UsablePoint(model, view.depth_image->point3D_ids[k], o, &xyz)) continue;
      const double depth = (view.depth_image->cam_from_world * xyz).z();
      if (depth > kMinCameraDepth) add(FromColmapPixel(view.depth_image->points2D[k]), depth);
    }
  }
  return g;
}

// Depth range [lo, hi] to search for keypoint i; kind says which rule gave it.
struct DepthRange {
  double lo = 0, hi = 0, centre = 0;
  RealLabelSource no_partner_source = RealLabelSource::kNoPartnerUnknownDepth;
  bool known = false;  // triangulated or interpolated
};

DepthRange KeypointDepthRange(const ViewGeometry& g, int i, const RealPairLabelOptions& o) {
  DepthRange r;
  const double tri = g.triangulated_depth[i];
  if (!std::isnan(tri)) {
    r = {tri * (1 - o.triangulated_depth_uncertainty), tri * (1 + o.triangulated_depth_uncertainty), tri,
         RealLabelSource::kNoPartnerTriangulated, true};
    return r;
  }
  const ImageFeatures& f = *g.view->features;
  const Eigen::Vector2d p = KeypointAt(f, i);
  std::vector<double> depths = g.depths.DepthsNear(p, o.depth_neighbour_radius_px * g.px_per_canonical);
  if (static_cast<int>(depths.size()) >= o.min_depth_neighbours) {
    const auto [lo, hi] = std::minmax_element(depths.begin(), depths.end());
    if (*hi / *lo - 1.0 <= o.max_depth_spread) {
      const double median = MedianOf(std::move(depths));
      return {median * (1 - o.interpolated_depth_uncertainty), median * (1 + o.interpolated_depth_uncertainty), median,
              RealLabelSource::kNoPartnerInterpolated, true};
    }
  }
  if (g.max_depth > 0) {
    r.lo = g.min_depth / o.unknown_depth_factor;
    r.hi = g.max_depth * o.unknown_depth_factor;
    r.centre = std::sqrt(r.lo * r.hi);
  }
  return r;
}

// Keypoint i of `from` at camera depth d, projected into `to` (project pixel
// convention); false when behind `to`.
bool ProjectAtDepth(const ViewGeometry& from, const ViewGeometry& to, const Eigen::Vector2d& normalized, double depth,
                    Eigen::Vector2d* pixel) {
  const Eigen::Vector3d p_in_world =
      from.world_from_cam * Eigen::Vector3d(normalized.x() * depth, normalized.y() * depth, depth);
  const Eigen::Vector3d p_in_to = to.view->image->cam_from_world * p_in_world;
  if (p_in_to.z() <= kMinCameraDepth) return false;
  *pixel = FromColmapPixel(ProjectToImage(*to.view->camera, p_in_to));
  return std::isfinite(pixel->x()) && std::isfinite(pixel->y());
}

bool InsideImage(const ViewGeometry& g, const Eigen::Vector2d& p) {
  return p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= g.width - 0.5 && p.y() <= g.height - 0.5;
}

// Liang-Barsky: does the segment a-b cross the image rectangle?
bool SegmentCrossesImage(const ViewGeometry& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() + 0.5, g.width - 0.5 - a.x(), a.y() + 0.5, g.height - 0.5 - a.y()};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Each kept keypoint's depth projected into the other view (NaN: unknown
// depth, behind the camera or outside the image).
std::vector<Eigen::Vector2d> CentreProjections(const ViewGeometry& from, const ViewGeometry& to,
                                               const std::vector<int>& kept, const RealPairLabelOptions& o) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> out(kept.size(), Eigen::Vector2d(nan, nan));
  for (size_t k = 0; k < kept.size(); ++k) {
    const DepthRange range = KeypointDepthRange(from, kept[k], o);
    if (!range.known) continue;
    const Eigen::Vector2d normalized =
        ImageToNormalized(*from.view->camera, ToColmapPixel(KeypointAt(*from.view->features, kept[k])));
    Eigen::Vector2d pixel;
    if (ProjectAtDepth(from, to, normalized, range.centre, &pixel) && InsideImage(to, pixel)) out[k] = pixel;
  }
  return out;
}

// For every kept keypoint of `from` not yet matched: the nearest unmatched
// kept keypoint of `to` to its projection, if within `radius` (else -1).
std::vector<int32_t> NearestToProjection(const std::vector<Eigen::Vector2d>& projections, const ViewGeometry& to,
                                         const std::vector<int>& kept_to, const std::vector<int32_t>& matched_from,
                                         const std::vector<int32_t>& matched_to, double radius) {
  std::vector<int32_t> nearest(projections.size(), -1);
  for (size_t k = 0; k < projections.size(); ++k) {
    if (matched_from[k] >= 0 || std::isnan(projections[k].x())) continue;
    double best = radius;
    for (size_t j = 0; j < kept_to.size(); ++j) {
      if (matched_to[j] >= 0) continue;
      const double d = (KeypointAt(*to.view->features, kept_to[j]) - projections[k]).norm();
      if (d <= best) {
        best = d;
        nearest[k] = static_cast<int32_t>(j);
      }
    }
  }
  return nearest;
}

struct SideLabels {
  std::vector<int32_t> matches;
  std::vector<uint8_t> in_view;
  std::vector<RealLabelSource> source;
};

// Labels the kept keypoints of `from` against those of `to`. Matches come in
// `track_match` (kept index in `to` or -1), decided for both sides at once.
SideLabels LabelSide(const ViewGeometry& from, const ViewGeometry& to, const std::vector<int>& kept_from,
                     const std::vector<int>& kept_to, const std::vector<int32_t>& track_match,
                     const RealPairLabelOptions& o) {
  SideLabels s;
  const size_t n = kept_from.size();
  s.matches.assign(n, kGtIgnored);
  s.in_view.assign(n, 0);
  s.source.assign(n, RealLabelSource::kIgnored);
  const double threshold = o.unmatched_distance_px * to.px_per_canonical;
  std::vector<Eigen::Vector2d> to_points;
  for (int j : kept_to) to_points.push_back(KeypointAt(*to.view->features, j));
  for (size_t k = 0; k < n; ++k) {
    if (track_match[k] >= 0) {
      s.matches[k] = track_match[k];
      s.in_view[k] = 1;
      s.source[k] = RealLabelSource::kTrack;
      continue;
    }
    const int i = kept_from[k];
    const DepthRange range = KeypointDepthRange(from, i, o);
    if (range.hi <= 0) continue;  // the image has no usable depth at all
    const Eigen::Vector2d normalized =
        ImageToNormalized(*from.view->camera, ToColmapPixel(KeypointAt(*from.view->features, i)));
    Eigen::Vector2d centre;
    if (range.known && ProjectAtDepth(from, to, normalized, range.centre, &centre)) {
      s.in_view[k] = InsideImage(to, centre) ? 1 : 0;
    }
    // The depth range as a polyline in `to` (log-spaced vertices; pieces
    // behind `to` are dropped).
    std::vector<std::vector<Eigen::Vector2d>> pieces(1);
    const double log_lo = std::log(range.lo), log_hi = std::log(range.hi);
    for (int t = 0; t < o.depth_samples; ++t) {
      const double depth = std::exp(log_lo + (log_hi - log_lo) * t / (o.depth_samples - 1));
      Eigen::Vector2d pixel;
      if (ProjectAtDepth(from, to, normalized, depth, &pixel)) {
        pieces.back().push_back(pixel);
      } else if (!pieces.back().empty()) {
        pieces.emplace_back();
      }
    }
    bool crosses = false;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& piece : pieces) {
      for (size_t v = 0; v < piece.size(); ++v) {
        const Eigen::Vector2d& a = piece[v];
        const Eigen::Vector2d& b = v + 1 < piece.size() ? piece[v + 1] : piece[v];
        crosses = crosses || SegmentCrossesImage(to, a, b);
        for (const Eigen::Vector2d& q : to_points) nearest = std::min(nearest, PointSegmentDistance(q, a, b));
      }
    }
    if (!crosses) {
      s.matches[k] = kGtUnmatched;
      s.source[k] = RealLabelSource::kOutOfView;
    } else if (nearest > threshold) {
      s.matches[k] = kGtUnmatched;
      s.source[k] = range.no_partner_source;
    }
  }
  return s;
}

}  // namespace

void RealPairLabelOptions::Check() const {
  SG_CHECK(num_keypoints > 0, "real pairs: --keypoints must be > 0, got ", num_keypoints);
  SG_CHECK(min_shared_points >= 1, "real pairs: --min-shared-points must be >= 1, got ", min_shared_points);
  SG_CHECK(canonical_long_side > 0, "real pairs: the canonical long side must be > 0");
  SG_CHECK(unmatched_distance_px > 0, "real pairs: --unmatched-distance must be > 0, got ", unmatched_distance_px);
  SG_CHECK(reprojection_match_px >= 0 && reprojection_match_px < unmatched_distance_px,
           "real pairs: --reprojection-match must lie in [0, --unmatched-distance), got ", reprojection_match_px);
  SG_CHECK(max_point_error_px > 0, "real pairs: --max-point-error must be > 0, got ", max_point_error_px);
  SG_CHECK(depth_neighbour_radius_px > 0 && min_depth_neighbours >= 1 && max_depth_spread >= 0,
           "real pairs: invalid depth interpolation settings");
  SG_CHECK(triangulated_depth_uncertainty >= 0 && triangulated_depth_uncertainty < 1 &&
               interpolated_depth_uncertainty >= 0 && interpolated_depth_uncertainty < 1,
           "real pairs: depth uncertainties must lie in [0, 1)");
  SG_CHECK(unknown_depth_factor >= 1, "real pairs: the unknown-depth factor must be >= 1");
  SG_CHECK(depth_samples >= 2, "real pairs: need >= 2 depth samples");
}

size_t RealPairLabels::NumMatches() const {
  return static_cast<size_t>(std::count_if(matches0.begin(), matches0.end(), [](int32_t m) { return m >= 0; }));
}

size_t RealPairLabels::NumUnmatched0() const {
  return static_cast<size_t>(std::count(matches0.begin(), matches0.end(), kGtUnmatched));
}

void CheckRealPairView(const RealPairView& view) {
  SG_CHECK(view.image && view.camera && view.features, "real pairs: incomplete view");
  const std::string& name = view.image->name;
  const ImageFeatures& f = *view.features;
  SG_CHECK(f.Size() >= view.image->points2D.size(), "real pairs: image ", name, " has ", f.Size(),
           " keypoints in the features but ", view.image->points2D.size(),
           " points2D in the model (were they imported from these features?)");
  for (size_t i = 0; i < view.image->points2D.size(); ++i) {
    const Eigen::Vector2d model_xy = FromColmapPixel(view.image->points2D[i]);
    SG_CHECK((model_xy - KeypointAt(f, static_cast<int>(i))).norm() <= kPoint2DTolerancePx, "real pairs: image ", name,
             " keypoint ", i, " is (", f.keypoints[2 * i], ", ", f.keypoints[2 * i + 1], ") in the features but (",
             model_xy.x(), ", ", model_xy.y(), ") in the model");
  }
  SG_CHECK(CameraModelSupportsProjection(view.camera->model_id), "real pairs: image ", name, ": camera model ",
           view.camera->Model().name, " has no projection here");
}

std::vector<int> StrongestKeypoints(const ImageFeatures& features, int count) {
  // The budget's choice (features/keypoint_budget.h), ordered strongest first
  // with the budget's tie rule, so a smaller budget is a prefix.
  const KeptKeypoints kept = SelectStrongestKeypoints(features, static_cast<size_t>(std::max(0, count)));
  std::vector<int> order(kept.indices.begin(), kept.indices.end());
  const bool has_scales = !features.scales.empty();
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (features.scores[a] != features.scores[b]) return features.scores[a] > features.scores[b];
    if (has_scales && features.scales[a] != features.scales[b]) return features.scales[a] > features.scales[b];
    return a < b;
  });
  return order;
}

RealPairLabels LabelRealPair(const Reconstruction& model, const RealPairView& view0, const RealPairView& view1,
                             const RealPairLabelOptions& o) {
  o.Check();
  CheckRealPairView(view0);
  CheckRealPairView(view1);
  RealPairLabels labels;
  labels.name0 = view0.image->name;
  labels.name1 = view1.image->name;
  for (const RealPairView* v : {&view0, &view1}) {
    SG_CHECK(static_cast<int>(v->features->Size()) >= o.num_keypoints, "real pairs: image ", v->image->name, " has ",
             v->features->Size(), " keypoints, fewer than the ", o.num_keypoints, " asked for");
  }
  labels.keypoints0 = StrongestKeypoints(*view0.features, o.num_keypoints);
  labels.keypoints1 = StrongestKeypoints(*view1.features, o.num_keypoints);
  const ViewGeometry g0 = MakeViewGeometry(model, view0, o);
  const ViewGeometry g1 = MakeViewGeometry(model, view1, o);

  // Matches: kept keypoints of both images observing one usable 3D point.
  std::unordered_map<uint64_t, int> kept1_by_point;
  for (size_t k = 0; k < labels.keypoints1.size(); ++k) {
    Eigen::Vector3d xyz;
    const uint64_t id = PointId(view1, labels.keypoints1[k]);
    if (UsablePoint(model, id, o, &xyz)) kept1_by_point.emplace(id, static_cast<int>(k));
  }
  std::vector<int32_t> track0(labels.keypoints0.size(), -1), track1(labels.keypoints1.size(), -1);
  for (size_t k = 0; k < labels.keypoints0.size(); ++k) {
    const uint64_t id = PointId(view0, labels.keypoints0[k]);
    const auto it = kept1_by_point.find(id);
    if (id == kInvalidPoint3DId || it == kept1_by_point.end() || track1[it->second] >= 0) continue;
    track0[k] = it->second;
    track1[it->second] = static_cast<int32_t>(k);
  }
  // Matches outside the tracks: mutual nearest reprojections of known depths.
  std::vector<uint8_t> by_reprojection0(track0.size(), 0), by_reprojection1(track1.size(), 0);
  if (o.reprojection_match_px > 0) {
    const std::vector<int32_t> near01 =
        NearestToProjection(CentreProjections(g0, g1, labels.keypoints0, o), g1, labels.keypoints1, track0, track1,
                            o.reprojection_match_px * g1.px_per_canonical);
    const std::vector<int32_t> near10 =
        NearestToProjection(CentreProjections(g1, g0, labels.keypoints1, o), g0, labels.keypoints0, track1, track0,
                            o.reprojection_match_px * g0.px_per_canonical);
    for (size_t k = 0; k < near01.size(); ++k) {
      const int32_t j = near01[k];
      if (j < 0 || near10[j] != static_cast<int32_t>(k)) continue;
      track0[k] = j;
      track1[j] = static_cast<int32_t>(k);
      by_reprojection0[k] = by_reprojection1[j] = 1;
    }
  }
  SideLabels s0 = LabelSide(g0, g1, labels.keypoints0, labels.keypoints1, track0, o);
  SideLabels s1 = LabelSide(g1, g0, labels.keypoints1, labels.keypoints0, track1, o);
  for (size_t k = 0; k < track0.size(); ++k) {
    if (by_reprojection0[k]) s0.source[k] = RealLabelSource::kReprojection;
  }
  for (size_t k = 0; k < track1.size(); ++k) {
    if (by_reprojection1[k]) s1.source[k] = RealLabelSource::kReprojection;
  }
  labels.matches0 = std::move(s0.matches);
  labels.in_view0 = std::move(s0.in_view);
  labels.source0 = std::move(s0.source);
  labels.matches1 = std::move(s1.matches);
  labels.in_view1 = std::move(s1.in_view);
  labels.source1 = std::move(s1.source);

  std::unordered_map<uint64_t, int> in1;
  for (uint64_t id : view1.image->point3D_ids) {
    if (id != kInvalidPoint3DId) in1.emplace(id, 1);
  }
  std::unordered_map<uint64_t, int> seen;
  for (uint64_t id : view0.image->point3D_ids) {
    if (id != kInvalidPoint3DId && in1.count(id) && seen.emplace(id, 1).second) ++labels.num_shared_points;
  }
  return labels;
}

}  // namespace sceneglue
