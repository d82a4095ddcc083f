// A keypoint budget for matching: the strongest `budget` keypoints of an
// image (by detection score, then by detector scale), and the way back from
// matches of the kept keypoints to matches of the full image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "features/image_features.h"

namespace sceneglue {

// The kept keypoints of one image: their indices in the full image, ascending.
struct KeptKeypoints {
  std::vector<int32_t> indices;
  size_t full_size = 0;

  bool IsAll() const { return indices.size() == full_size; }
};

// Which keypoints a budget keeps: all when `budget` is 0 or >= the image's
// count; otherwise the `budget` highest scores, ties broken by larger scale
// (COLMAP's SIFT stores one score for every keypoint), then by lower index,
// so the choice does not depend on the sort's implementation.
KeptKeypoints SelectStrongestKeypoints(const ImageFeatures& features, size_t budget);

// The features of the kept keypoints only, in the order of `kept.indices`.
ImageFeatures SubsetFeatures(const ImageFeatures& features, const KeptKeypoints& kept);

// Matches between two subsets -> matches between the full images: indices are
// mapped back; keypoints the budget dropped are unmatched (-1, score 0,
// visibility 0).
PairMatches ExpandSubsetMatches(const PairMatches& subset_matches, const KeptKeypoints& kept0,
                                const KeptKeypoints& kept1);

}  // namespace sceneglue
