// Built-in geometric verification of the matches stored in a COLMAP
// database, writing two_view_geometries (inlier matches + config code), as an
// alternative to `colmap matches_importer`:
//  - robust: OpenCV's USAC (MAGSAC++) estimators for F and H, and E when the
//    intrinsics are trusted; the config code follows COLMAP's rules;
//  - from known poses: the symmetric epipolar distance of each match under the
//    relative pose of a reference model (HLoc's triangulation check).
#pragma once

#include <string>
#include <vector>

#include "colmap_bridge/database.h"
#include "pairs/pair_file.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct RobustVerificationOptions {
  double max_error = 4.0;  // pixels (COLMAP's default)
  double confidence = 0.999;
  int max_num_trials = 20000;
  int min_num_inliers = 15;
  double max_h_inlier_ratio = 0.8;     // H inliers / F inliers above this: planar or panoramic
  double min_e_f_inlier_ratio = 0.95;  // E inliers / F inliers at least this: calibrated (COLMAP's default)
  bool use_essential = false;          // estimate E where both cameras have a known focal length
  void Check() const;
};

struct PoseVerificationOptions {
  double max_error = 4.0;  // pixels, converted with each camera's mean focal length
  int min_num_inliers = 15;
  void Check() const;
};

struct VerificationStats {
  size_t pairs = 0;
  size_t verified_pairs = 0;  // >= min_num_inliers
  size_t inliers = 0;
  size_t skipped_pairs = 0;  // no stored matches
};

// One pair's two-view geometry from its matches, by COLMAP's rules: F and H
// by USAC (MAGSAC++), E too when use_essential and both cameras have a prior
// focal length; H wins when its inliers exceed max_h_inlier_ratio of F's
// (planar or panoramic), else E when it keeps min_e_f_inlier_ratio of F's
// inliers (calibrated), else F (uncalibrated); fewer than min_num_inliers:
// degenerate, no inliers. image_points{0,1}[k] are the two keypoints of
// matches[k] in COLMAP pixels. Pure: no database.
TwoViewGeometry EstimateTwoViewGeometry(const Camera& camera0, const Camera& camera1,
                                        const std::vector<Eigen::Vector2d>& image_points0,
                                        const std::vector<Eigen::Vector2d>& image_points1,
                                        const std::vector<FeatureMatch>& matches,
                                        const RobustVerificationOptions& options);

// `pairs` name images of the database; pairs with no matches row are skipped.
VerificationStats VerifyMatchesRobust(ColmapDatabase& database, const std::vector<ImagePair>& pairs,
                                      const RobustVerificationOptions& options);
// Every image of `pairs` must be in `reference` (by name) with a supported camera.
VerificationStats VerifyMatchesFromPoses(ColmapDatabase& database, const std::vector<ImagePair>& pairs,
                                         const Reconstruction& reference, const PoseVerificationOptions& options);

}  // namespace sceneglue
