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
#include "scene/reconstruction.h"
#include "pairs/pair_file.h"

namespace sceneglue {

struct RobustVerificationOptions {
  double max_error = 4.0;          // pixels (COLMAP's default)
  double confidence = 0.999;
  int max_num_trials = 20000;
  int min_num_inliers = 15;
  double max_h_inlier_ratio = 0.8;  // H inliers / F inliers above this: planar or panoramic
  bool use_essential = false;       // estimate E where both cameras have a known focal length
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
  size_t skipped_pairs = 0;   // no stored matches
};

// `pairs` name images of the database; pairs with no matches row are skipped.
VerificationStats VerifyMatchesRobust(ColmapDatabase& database, const std::vector<ImagePair>& pairs,
                                      const RobustVerificationOptions& options);
// Every image of `pairs` must be in `reference` (by name) with a supported camera.
VerificationStats VerifyMatchesFromPoses(ColmapDatabase& database, const std::vector<ImagePair>& pairs,
                                         const Reconstruction& reference, const PoseVerificationOptions& options);

}  // namespace sceneglue
