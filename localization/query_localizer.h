// SfM-based query localization (HLoc's localize_sfm): 2D-3D correspondences
// from the matches of a query with its retrieved reference images, optional
// covisibility clustering, then absolute pose by P3P LO-RANSAC + refinement.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "features/image_features.h"
#include "localization/absolute_pose.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct LocalizerOptions {
  AbsolutePoseOptions pose;
  bool covisibility_clustering = false;
  void Check() const { pose.Check(); }
};

struct QueryCorrespondences {
  std::vector<Eigen::Vector2d> points2D;  // COLMAP pixel convention
  std::vector<Eigen::Vector3d> points3D;
  std::vector<size_t> keypoint_ids;  // query keypoint of each correspondence
  std::vector<uint64_t> point3D_ids;
  size_t num_matches = 0;  // matches to retrieved images, before the 3D filter
};

struct QueryLocalization {
  bool success = false;
  Rigid3d cam_from_world;
  AbsolutePoseStats stats;
  size_t num_retrieved = 0;  // retrieved images found in the model
  size_t num_matches = 0;
  size_t num_correspondences = 0;
  int cluster = -1;  // index of the winning cluster when clustering
  size_t num_clusters = 0;
};

// One retrieved reference image and the query's matches to it.
struct RetrievedMatches {
  std::string reference_name;
  PairMatches matches;  // query keypoints -> reference keypoints (= the model image's points2D indices)
};

class QueryLocalizer {
 public:
  QueryLocalizer(const Reconstruction& reference, const LocalizerOptions& options);

  // Every query keypoint matched to a reference keypoint with a 3D point,
  // keeping all distinct 3D points per query keypoint. Unknown reference
  // names are skipped (counted out of num_retrieved).
  QueryCorrespondences Correspondences(const ImageFeatures& query, const std::vector<RetrievedMatches>& retrieved,
                                       const std::vector<uint32_t>& only_images = {}) const;

  QueryLocalization Localize(const Camera& camera, const ImageFeatures& query,
                             const std::vector<RetrievedMatches>& retrieved) const;

  // Connected components of the retrieved images linked by shared 3D points, largest first.
  std::vector<std::vector<uint32_t>> CovisibilityClusters(const std::vector<uint32_t>& image_ids) const;

  const ModelImage* FindImage(const std::string& name) const;

 private:
  const Reconstruction& reference_;
  LocalizerOptions options_;
  std::map<std::string, uint32_t> ids_by_name_;
};

}  // namespace sceneglue
