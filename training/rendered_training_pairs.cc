#include "training/rendered_training_pairs.h"

#include <cmath>
#include <limits>
#include <random>

#include "features/sift_extractor.h"
#include "util/error.h"

namespace sceneglue {

void RenderedPairOptions::Check() const {
  SG_CHECK(min_baseline_deg >= 0 && min_baseline_deg <= max_baseline_deg && max_baseline_deg < 90,
           "rendered pairs: need 0 <= min_baseline_deg <= max_baseline_deg < 90");
  SG_CHECK(min_distance_m > 2.0 && min_distance_m <= max_distance_m,
           "rendered pairs: need 2 < min_distance_m <= max_distance_m (boxes stand within 3 m of the target)");
  SG_CHECK(max_distance_ratio >= 1, "rendered pairs: max_distance_ratio must be >= 1");
  SG_CHECK(min_focal_ratio > 0 && min_focal_ratio <= max_focal_ratio,
           "rendered pairs: need 0 < min <= max focal ratio");
  SG_CHECK(max_roll_deg >= 0 && max_roll_deg <= 180, "rendered pairs: max_roll_deg in [0, 180]");
  SG_CHECK(min_boxes >= 0 && min_boxes <= max_boxes && max_occluders >= 0, "rendered pairs: bad box/occluder counts");
  SG_CHECK(occlusion_depth_tolerance > 0 && occlusion_depth_tolerance < 1,
           "rendered pairs: occlusion_depth_tolerance in (0, 1)");
}

namespace {

constexpr double kDegree = M_PI / 180.0;
// Scene layout, metres: the ground's half size, where boxes stand (within
// this distance of the target) and the wall panels behind it.
constexpr double kGroundHalfSize = 12.0;
constexpr double kBoxRegion = 3.0;
constexpr double kMinWallDistance = 5.0, kWallDistanceRange = 4.0;
constexpr double kMaxCameraAzimuthDeg = 60.0;  // cameras face the walls from +x
constexpr double kMinCropFraction = 0.3;       // texture crops cover at least this share of a photo's width

// A random crop of a random photo with about the given aspect (width / height).
cv::Mat RandomCrop(const std::vector<cv::Mat>& photos, double aspect, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cv::Mat& photo = photos[rng() % photos.size()];
  aspect = std::clamp(aspect, 0.25, 4.0);
  int width = static_cast<int>(photo.cols * (kMinCropFraction + unit(rng) * (1 - kMinCropFraction)));
  int height = static_cast<int>(width / aspect);
  if (height > photo.rows) {
    height = photo.rows;
    width = std::min(photo.cols, static_cast<int>(height * aspect));
  }
  width = std::max(width, 16);
  height = std::max(height, 16);
  const int x = static_cast<int>(unit(rng) * (photo.cols - width + 1));
  const int y = static_cast<int>(unit(rng) * (photo.rows - height + 1));
  return photo(cv::Rect(std::min(x, photo.cols - width), std::min(y, photo.rows - height), width, height)).clone();
}

// A vertical textured panel centred at `center` (bottom edge on z = bottom),
// its horizontal edge along `direction`.
TexturedRectangle VerticalPanel(const Eigen::Vector3d& center, const Eigen::Vector3d& direction, double width,
                                double bottom, double height, double shade, const std::vector<cv::Mat>& photos,
                                std::mt19937_64& rng) {
  const Eigen::Vector3d along = direction.normalized() * width;
  const Eigen::Vector3d corner(center.x() - along.x() / 2, center.y() - along.y() / 2, bottom + height);
  return {corner, along, Eigen::Vector3d(0, 0, -height), RandomCrop(photos, width / height, rng), shade};
}

// Projections of `features` (view a) into view b, pixel centres at integers;
// infinite where the point is not the visible surface in b.
std::vector<cv::Point2d> ProjectThroughScene(const SyntheticScene& scene, const ImageFeatures& features,
                                             const PinholeIntrinsics& in_a, const Rigid3d& a_from_world,
                                             const PinholeIntrinsics& in_b, const Rigid3d& b_from_world,
                                             double tolerance, RenderedPairStats* stats) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<cv::Point2d> projected(features.Size(), cv::Point2d(inf, inf));
  std::vector<Eigen::Vector2d> points(features.Size());
  // Feature coordinates have pixel centres at integers, the renderer COLMAP's (+0.5).
  for (size_t i = 0; i < features.Size(); ++i) {
    points[i] = Eigen::Vector2d(features.keypoints[2 * i] + 0.5, features.keypoints[2 * i + 1] + 0.5);
  }
  const std::vector<double> depth_a = SurfaceDepths(scene, in_a, a_from_world, points);
  const Rigid3d b_from_a = b_from_world * a_from_world.Inverse();
  std::vector<size_t> candidates;
  std::vector<Eigen::Vector2d> in_b_points;
  std::vector<double> depth_in_b;
  for (size_t i = 0; i < features.Size(); ++i) {
    if (!std::isfinite(depth_a[i])) continue;
    const Eigen::Vector3d p_in_a(depth_a[i] * (points[i].x() - in_a.cx) / in_a.fx,
                                 depth_a[i] * (points[i].y() - in_a.cy) / in_a.fy, depth_a[i]);
    const Eigen::Vector3d p_in_b = b_from_a * p_in_a;
    if (p_in_b.z() <= 0) continue;
    const Eigen::Vector2d uv(in_b.fx * p_in_b.x() / p_in_b.z() + in_b.cx, in_b.fy * p_in_b.y() / p_in_b.z() + in_b.cy);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() > in_b.width || uv.y() > in_b.height) continue;
    candidates.push_back(i);
    in_b_points.push_back(uv);
    depth_in_b.push_back(p_in_b.z());
  }
  const std::vector<double> surface_b = SurfaceDepths(scene, in_b, b_from_world, in_b_points);
  int visible = 0, occluded = 0;
  for (size_t c = 0; c < candidates.size(); ++c) {
    if (std::isfinite(surface_b[c]) && std::abs(surface_b[c] - depth_in_b[c]) <= tolerance * depth_in_b[c]) {
      projected[candidates[c]] = cv::Point2d(in_b_points[c].x() - 0.5, in_b_points[c].y() - 0.5);
      ++visible;
    } else {
      ++occluded;
    }
  }
  if (stats) {
    stats->num_visible = visible;
    stats->num_occluded = occluded;
    stats->num_out_of_view = static_cast<int>(features.Size()) - visible - occluded;
  }
  return projected;
}

}  // namespace

RenderedTrainingPair GenerateRenderedTrainingPair(const std::vector<cv::Mat>& photos,
                                                  const TrainingPairOptions& options, uint64_t seed) {
  options.Check();
  const RenderedPairOptions& r = options.rendered;
  r.Check();
  SG_CHECK(!photos.empty(), "rendered pairs: no photos");
  for (const cv::Mat& photo : photos) {
    SG_CHECK(photo.type() == CV_8UC1 && photo.cols >= 64 && photo.rows >= 64,
             "rendered pairs: photos must be 8-bit gray and at least 64x64");
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + unit(rng) * (hi - lo); };

  SyntheticScene scene;
  const double g = kGroundHalfSize;
  scene.rectangles.push_back({Eigen::Vector3d(-g, -g, 0), Eigen::Vector3d(2 * g, 0, 0), Eigen::Vector3d(0, 2 * g, 0),
                              RandomCrop(photos, 1.0, rng), 0.9});
  // Two wall panels behind the target at different depths and angles, so the
  // background is not one plane.
  for (int side : {-1, 1}) {
    const double distance = kMinWallDistance + unit(rng) * kWallDistanceRange;
    const double angle = uniform(-25, 25) * kDegree;
    const Eigen::Vector3d center(-distance, side * uniform(2.0, 5.0), 0);
    scene.rectangles.push_back(VerticalPanel(center, Eigen::Vector3d(-std::sin(angle), std::cos(angle), 0),
                                             uniform(8, 12), 0, uniform(4, 7), uniform(0.8, 1.0), photos, rng));
  }
  const int num_boxes = r.min_boxes + static_cast<int>(rng() % (r.max_boxes - r.min_boxes + 1));
  for (int b = 0; b < num_boxes; ++b) {
    const Eigen::Vector3d base((unit(rng) - 0.5) * 2 * kBoxRegion, (unit(rng) - 0.5) * 2 * kBoxRegion, 0);
    const Eigen::Vector3d size(uniform(0.5, 2.0), uniform(0.5, 2.0), uniform(0.4, 2.2));
    AddBox(
        base, size, unit(rng) * M_PI / 2, uniform(0.7, 1.0),
        [&](double w, double h) { return RandomCrop(photos, w / h, rng); }, &scene);
  }

  // Cameras on the +x side looking at a jittered target, a wide baseline in azimuth.
  const Eigen::Vector3d target(uniform(-0.5, 0.5), uniform(-0.5, 0.5), uniform(0.5, 1.5));
  const double azimuth0 = uniform(-kMaxCameraAzimuthDeg, kMaxCameraAzimuthDeg) * kDegree;
  const double baseline = (rng() % 2 ? 1 : -1) * uniform(r.min_baseline_deg, r.max_baseline_deg) * kDegree;
  const double distance0 = uniform(r.min_distance_m, r.max_distance_m);
  const double ratio = std::exp(uniform(-1, 1) * std::log(r.max_distance_ratio));
  const double distance1 = std::clamp(distance0 * ratio, r.min_distance_m, r.max_distance_m * r.max_distance_ratio);
  Eigen::Vector3d centers[2];
  Rigid3d poses[2];
  PinholeIntrinsics intrinsics[2];
  for (int v = 0; v < 2; ++v) {
    const double azimuth = v == 0 ? azimuth0 : azimuth0 + baseline;
    const double distance = v == 0 ? distance0 : distance1;
    centers[v] = target + Eigen::Vector3d(distance * std::cos(azimuth), distance * std::sin(azimuth), 0);
    centers[v].z() = uniform(1.0, 3.0);
    const Eigen::Vector3d look_at =
        target + Eigen::Vector3d(uniform(-0.3, 0.3), uniform(-0.3, 0.3), uniform(-0.3, 0.3));
    const Rigid3d upright = LookAt(centers[v], look_at);
    const Eigen::Quaterniond roll(
        Eigen::AngleAxisd(uniform(-r.max_roll_deg, r.max_roll_deg) * kDegree, Eigen::Vector3d::UnitZ()));
    poses[v] = Rigid3d(roll * upright.rotation, roll * upright.translation);
    PinholeIntrinsics& in = intrinsics[v];
    in.width = options.width;
    in.height = options.height;
    in.fx = in.fy = uniform(r.min_focal_ratio, r.max_focal_ratio) * options.width;
    in.cx = options.width / 2.0;
    in.cy = options.height / 2.0;
  }
  // Thin panels between the target and one of the cameras: occlusions.
  const int num_occluders = r.max_occluders > 0 ? static_cast<int>(rng() % (r.max_occluders + 1)) : 0;
  for (int o = 0; o < num_occluders; ++o) {
    const Eigen::Vector3d& camera = centers[rng() % 2];
    Eigen::Vector3d spot = target + uniform(0.35, 0.7) * (camera - target);
    const Eigen::Vector3d towards = (camera - target).normalized();
    const Eigen::Vector3d across(-towards.y(), towards.x(), 0);
    spot += uniform(-1.0, 1.0) * across;
    scene.rectangles.push_back(VerticalPanel(Eigen::Vector3d(spot.x(), spot.y(), 0), across, uniform(0.15, 0.8), 0,
                                             uniform(1.0, 4.0), uniform(0.6, 1.0), photos, rng));
  }

  RenderedTrainingPair out;
  out.intrinsics0 = intrinsics[0];
  out.intrinsics1 = intrinsics[1];
  out.cam0_from_world = poses[0];
  out.cam1_from_world = poses[1];
  const cv::Mat view0 = AugmentPhotometric(RenderView(scene, intrinsics[0], poses[0]).image, options.photometric, rng);
  const cv::Mat view1 = AugmentPhotometric(RenderView(scene, intrinsics[1], poses[1]).image, options.photometric, rng);
  SiftOptions sift_options;
  sift_options.resize_max = 0;
  const SiftExtractor sift(sift_options);
  TrainingPair& pair = out.pair;
  pair.h = cv::Matx33d::eye();
  pair.features0 = sift.ExtractExactly(view0, options.num_keypoints, rng());
  pair.features1 = sift.ExtractExactly(view1, options.num_keypoints, rng());
  const double tolerance = r.occlusion_depth_tolerance;
  const std::vector<cv::Point2d> p01 = ProjectThroughScene(scene, pair.features0, intrinsics[0], poses[0],
                                                           intrinsics[1], poses[1], tolerance, &out.stats);
  const std::vector<cv::Point2d> p10 =
      ProjectThroughScene(scene, pair.features1, intrinsics[1], poses[1], intrinsics[0], poses[0], tolerance, nullptr);
  pair.ground_truth = ComputeProjectedGroundTruth(pair.features0, pair.features1, p01, p10, options.ground_truth);
  if (options.descriptor_scales.size() > 1) {
    pair.features0 = sift.DescribeAtScales(view0, pair.features0, options.descriptor_scales);
    pair.features1 = sift.DescribeAtScales(view1, pair.features1, options.descriptor_scales);
  }
  return out;
}

}  // namespace sceneglue
