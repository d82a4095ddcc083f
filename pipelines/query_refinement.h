// `localize --refine`: a query's keypoints refined against the reference
// observations they match (refine/keypoint_refiner.h), before PnP. Each query
// keypoint matched to reference keypoints that have a 3D point is aligned to
// the one of them in the closest view (the reference image with the most such
// matches to the query; the first one listed, often across the widest
// baseline, moved fountain-P11's end views away): the reference observation
// is the fixed anchor and only the query's keypoints change, so the query's
// 2D positions move towards where that reference image shows the same surface.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "features/image_features.h"
#include "localization/query_localizer.h"
#include "refine/keypoint_refiner.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct ReferenceView {
  const ModelImage* image = nullptr;  // its points2D are the matches' reference keypoints
  cv::Mat gray;                       // 8-bit
  // Scales / orientations of its keypoints (the reference features file), or
  // null: the refinement's default patch size, no rotation.
  const ImageFeatures* features = nullptr;
};

// Moves `query`'s keypoints in place; `references[k]` belongs to `retrieved[k]`.
KeypointRefinementStats RefineQueryKeypoints(const cv::Mat& query_gray, ImageFeatures& query,
                                             const std::vector<RetrievedMatches>& retrieved,
                                             const std::vector<ReferenceView>& references,
                                             const KeypointRefinementOptions& options);

}  // namespace sceneglue
