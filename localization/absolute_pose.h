// Absolute camera pose from 2D-3D correspondences: RANSAC over the P3P
// solver (MSAC scoring, adaptive stopping, local optimisation of every new
// best model), then a final Ceres refinement of the pose with the camera's
// own distortion model and a robust (Cauchy) loss.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3d.h"
#include "scene/camera_models.h"

namespace sceneglue {

struct AbsolutePoseOptions {
  double max_error_px = 12.0;  // HLoc's Aachen threshold
  double confidence = 0.9999;
  int min_iterations = 100;
  int max_iterations = 10000;
  int min_num_inliers = 10;
  bool refine = true;          // final Ceres refinement
  double loss_scale_px = 1.0;  // Cauchy loss scale of the refinement
  uint64_t seed = 0;
  void Check() const;
};

struct AbsolutePoseStats {
  bool success = false;
  size_t num_correspondences = 0;
  size_t iterations = 0;
  size_t num_inliers = 0;
  double score = 0;  // MSAC cost of the returned pose (lower is better)
  size_t local_optimizations = 0;
  std::vector<char> inlier_mask;
};

// `points2D` in COLMAP's pixel convention, matching `points3D` in world
// coordinates. Returns the stats; `cam_from_world` is set on success.
AbsolutePoseStats EstimateAbsolutePose(const Camera& camera, const std::vector<Eigen::Vector2d>& points2D,
                                       const std::vector<Eigen::Vector3d>& points3D, const AbsolutePoseOptions& options,
                                       Rigid3d* cam_from_world);

// Non-linear least squares refinement of `cam_from_world` on the given
// correspondences (robust loss when loss_scale_px > 0).
void RefineAbsolutePose(const Camera& camera, const std::vector<Eigen::Vector2d>& points2D,
                        const std::vector<Eigen::Vector3d>& points3D, double loss_scale_px, int max_iterations,
                        Rigid3d* cam_from_world);

}  // namespace sceneglue
