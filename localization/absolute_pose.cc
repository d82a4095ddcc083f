#include "localization/absolute_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "localization/p3p.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr int kLocalOptimizationIterations = 10;
constexpr int kFinalRefinementIterations = 100;

// Templated projection of the models of camera_models.h (for autodiff).
template <typename T>
void Project(int model_id, const double* p, const T* in_camera, T* pixel) {
  const T x = in_camera[0] / in_camera[2], y = in_camera[1] / in_camera[2];
  double fx, fy, cx, cy, k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  switch (model_id) {
    case 0:
      fx = fy = p[0];
      cx = p[1];
      cy = p[2];
      break;
    case 1:
      fx = p[0];
      fy = p[1];
      cx = p[2];
      cy = p[3];
      break;
    case 2:
      fx = fy = p[0];
      cx = p[1];
      cy = p[2];
      k1 = p[3];
      break;
    case 3:
      fx = fy = p[0];
      cx = p[1];
      cy = p[2];
      k1 = p[3];
      k2 = p[4];
      break;
    default:
      fx = p[0];
      fy = p[1];
      cx = p[2];
      cy = p[3];
      k1 = p[4];
      k2 = p[5];
      p1 = p[6];
      p2 = p[7];
      break;
  }
  const T r2 = x * x + y * y;
  const T radial = T(1) + k1 * r2 + k2 * r2 * r2;
  const T xd = x * radial + T(2 * p1) * x * y + p2 * (r2 + T(2) * x * x);
  const T yd = y * radial + p1 * (r2 + T(2) * y * y) + T(2 * p2) * x * y;
  pixel[0] = fx * xd + cx;
  pixel[1] = fy * yd + cy;
}

struct ReprojectionResidual {
  ReprojectionResidual(const Camera& camera, const Eigen::Vector2d& observed, const Eigen::Vector3d& point)
      : model_id(camera.model_id), params(camera.params), observed(observed), point(point) {}
  template <typename T>
  bool operator()(const T* angle_axis, const T* translation, T* residual) const {
    const T world[3] = {T(point.x()), T(point.y()), T(point.z())};
    T in_camera[3];
    ceres::AngleAxisRotatePoint(angle_axis, world, in_camera);
    for (int i = 0; i < 3; ++i) in_camera[i] += translation[i];
    T pixel[2];
    Project(model_id, params.data(), in_camera, pixel);
    residual[0] = pixel[0] - T(observed.x());
    residual[1] = pixel[1] - T(observed.y());
    return true;
  }
  int model_id;
  std::vector<double> params;
  Eigen::Vector2d observed;
  Eigen::Vector3d point;
};

double SquaredError(const Camera& camera, const Rigid3d& pose, const Eigen::Vector2d& observed,
                    const Eigen::Vector3d& point) {
  const Eigen::Vector3d p = pose * point;
  if (p.z() <= 1e-9) return std::numeric_limits<double>::infinity();
  return (ProjectToImage(camera, p) - observed).squaredNorm();
}

// MSAC cost and inliers of `pose`.
double Score(const Camera& camera, const Rigid3d& pose, const std::vector<Eigen::Vector2d>& points2D,
             const std::vector<Eigen::Vector3d>& points3D, double threshold2, std::vector<char>* mask) {
  double cost = 0;
  if (mask) mask->assign(points2D.size(), 0);
  for (size_t i = 0; i < points2D.size(); ++i) {
    const double e = SquaredError(camera, pose, points2D[i], points3D[i]);
    if (e < threshold2) {
      cost += e;
      if (mask) (*mask)[i] = 1;
    } else {
      cost += threshold2;
    }
  }
  return cost;
}

void Subset(const std::vector<char>& mask, const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector3d>& b,
            std::vector<Eigen::Vector2d>* sa, std::vector<Eigen::Vector3d>* sb) {
  sa->clear();
  sb->clear();
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    sa->push_back(a[i]);
    sb->push_back(b[i]);
  }
}

}  // namespace

void AbsolutePoseOptions::Check() const {
  SG_CHECK(max_error_px > 0, "absolute pose: max_error_px must be > 0, got ", max_error_px);
  SG_CHECK(confidence > 0 && confidence < 1, "absolute pose: confidence must be in (0, 1)");
  SG_CHECK(min_iterations >= 1 && max_iterations >= min_iterations,
           "absolute pose: need 1 <= min_iterations <= max_iterations");
  SG_CHECK(min_num_inliers >= 3, "absolute pose: min_num_inliers must be >= 3");
  SG_CHECK(loss_scale_px >= 0, "absolute pose: loss_scale_px must be >= 0");
}

void RefineAbsolutePose(const Camera& camera, const std::vector<Eigen::Vector2d>& points2D,
                        const std::vector<Eigen::Vector3d>& points3D, double loss_scale_px, int max_iterations,
                        Rigid3d* cam_from_world) {
  SG_CHECK(CameraModelSupportsProjection(camera.model_id), "pose refinement: camera model ", camera.Model().name,
           " is not supported");
  const Eigen::AngleAxisd rotation(cam_from_world->rotation);
  double angle_axis[3], translation[3];
  for (int i = 0; i < 3; ++i) {
    angle_axis[i] = rotation.angle() * rotation.axis()[i];
    translation[i] = cam_from_world->translation[i];
  }
  ceres::Problem problem;
  for (size_t i = 0; i < points2D.size(); ++i) {
    auto* cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 3, 3>(
        new ReprojectionResidual(camera, points2D[i], points3D[i]));
    problem.AddResidualBlock(cost, loss_scale_px > 0 ? new ceres::CauchyLoss(loss_scale_px) : nullptr, angle_axis,
                             translation);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Eigen::Vector3d aa(angle_axis[0], angle_axis[1], angle_axis[2]);
  const double angle = aa.norm();
  const Eigen::Quaterniond q =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle)) : Eigen::Quaterniond::Identity();
  *cam_from_world = Rigid3d(q, Eigen::Vector3d(translation[0], translation[1], translation[2]));
}

AbsolutePoseStats EstimateAbsolutePose(const Camera& camera, const std::vector<Eigen::Vector2d>& points2D,
                                       const std::vector<Eigen::Vector3d>& points3D, const AbsolutePoseOptions& options,
                                       Rigid3d* cam_from_world) {
  options.Check();
  SG_CHECK(points2D.size() == points3D.size(), "absolute pose: ", points2D.size(), " 2D points but ", points3D.size(),
           " 3D points");
  AbsolutePoseStats stats;
  stats.num_correspondences = points2D.size();
  if (points2D.size() < static_cast<size_t>(std::max(3, options.min_num_inliers))) return stats;
  std::vector<Eigen::Vector3d> bearings(points2D.size());
  for (size_t i = 0; i < points2D.size(); ++i)
    bearings[i] = ImageToNormalized(camera, points2D[i]).homogeneous().normalized();

  const double threshold2 = options.max_error_px * options.max_error_px;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, points2D.size() - 1);
  Rigid3d best;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<char> best_mask, mask;
  size_t needed = options.max_iterations;
  std::vector<Eigen::Vector2d> sub2;
  std::vector<Eigen::Vector3d> sub3;
  for (stats.iterations = 0;
       stats.iterations < needed && stats.iterations < static_cast<size_t>(options.max_iterations);
       ++stats.iterations) {
    size_t idx[3];
    idx[0] = pick(rng);
    do idx[1] = pick(rng);
    while (idx[1] == idx[0]);
    do idx[2] = pick(rng);
    while (idx[2] == idx[0] || idx[2] == idx[1]);
    const Eigen::Vector3d f[3] = {bearings[idx[0]], bearings[idx[1]], bearings[idx[2]]};
    const Eigen::Vector3d X[3] = {points3D[idx[0]], points3D[idx[1]], points3D[idx[2]]};
    for (const Rigid3d& pose : SolveP3P(f, X)) {
      double cost = Score(camera, pose, points2D, points3D, threshold2, &mask);
      if (cost >= best_cost) continue;
      Rigid3d candidate = pose;
      // Local optimisation: least squares on the inliers, kept when it lowers the cost.
      const size_t inliers = std::count(mask.begin(), mask.end(), 1);
      if (inliers >= 6) {
        Subset(mask, points2D, points3D, &sub2, &sub3);
        Rigid3d refined = pose;
        RefineAbsolutePose(camera, sub2, sub3, 0.0, kLocalOptimizationIterations, &refined);
        std::vector<char> refined_mask;
        const double refined_cost = Score(camera, refined, points2D, points3D, threshold2, &refined_mask);
        ++stats.local_optimizations;
        if (refined_cost < cost) {
          candidate = refined;
          cost = refined_cost;
          mask = refined_mask;
        }
      }
      best = candidate;
      best_cost = cost;
      best_mask = mask;
      const double ratio = static_cast<double>(std::count(mask.begin(), mask.end(), 1)) / points2D.size();
      const double fail = 1.0 - ratio * ratio * ratio;
      needed = fail <= 1e-12 ? options.min_iterations
                             : static_cast<size_t>(std::ceil(std::log(1 - options.confidence) / std::log(fail)));
      needed = std::max<size_t>(needed, options.min_iterations);
    }
  }
  if (best_mask.empty()) return stats;
  if (options.refine) {
    Subset(best_mask, points2D, points3D, &sub2, &sub3);
    if (sub2.size() >= 3) {
      RefineAbsolutePose(camera, sub2, sub3, options.loss_scale_px, kFinalRefinementIterations, &best);
      best_cost = Score(camera, best, points2D, points3D, threshold2, &best_mask);
    }
  }
  stats.num_inliers = std::count(best_mask.begin(), best_mask.end(), 1);
  stats.score = best_cost;
  stats.inlier_mask = best_mask;
  stats.success = stats.num_inliers >= static_cast<size_t>(options.min_num_inliers);
  if (stats.success) *cam_from_world = best;
  return stats;
}

}  // namespace sceneglue
