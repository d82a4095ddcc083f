#include "features/keypoint_budget.h"

#include <algorithm>
#include <numeric>

#include "util/error.h"

namespace sceneglue {

KeptKeypoints SelectStrongestKeypoints(const ImageFeatures& features, size_t budget) {
  KeptKeypoints kept;
  kept.full_size = features.Size();
  kept.indices.resize(kept.full_size);
  std::iota(kept.indices.begin(), kept.indices.end(), 0);
  if (budget == 0 || budget >= kept.full_size) return kept;
  const bool has_scales = !features.scales.empty();
  auto stronger = [&](int32_t a, int32_t b) {
    if (features.scores[a] != features.scores[b]) return features.scores[a] > features.scores[b];
    if (has_scales && features.scales[a] != features.scales[b]) return features.scales[a] > features.scales[b];
    return a < b;
  };
  std::nth_element(kept.indices.begin(), kept.indices.begin() + budget, kept.indices.end(), stronger);
  kept.indices.resize(budget);
  std::sort(kept.indices.begin(), kept.indices.end());
  return kept;
}

ImageFeatures SubsetFeatures(const ImageFeatures& features, const KeptKeypoints& kept) {
  SG_CHECK(kept.full_size == features.Size(), "keypoint budget: selection made for ", kept.full_size,
           " keypoints applied to an image with ", features.Size());
  if (kept.IsAll()) return features;
  ImageFeatures subset;
  subset.descriptor_dim = features.descriptor_dim;
  subset.width = features.width;
  subset.height = features.height;
  const size_t dim = static_cast<size_t>(features.descriptor_dim);
  for (const int32_t i : kept.indices) {
    subset.keypoints.push_back(features.keypoints[2 * i]);
    subset.keypoints.push_back(features.keypoints[2 * i + 1]);
    subset.scores.push_back(features.scores[i]);
    if (!features.scales.empty()) subset.scales.push_back(features.scales[i]);
    if (!features.orientations.empty()) subset.orientations.push_back(features.orientations[i]);
    subset.descriptors.insert(subset.descriptors.end(), features.descriptors.begin() + i * dim,
                              features.descriptors.begin() + (i + 1) * dim);
  }
  return subset;
}

PairMatches ExpandSubsetMatches(const PairMatches& subset_matches, const KeptKeypoints& kept0,
                                const KeptKeypoints& kept1) {
  SG_CHECK(subset_matches.matches0.size() == kept0.indices.size(), "keypoint budget: ", subset_matches.matches0.size(),
           " matches for ", kept0.indices.size(), " kept keypoints of image 0");
  PairMatches full;
  full.num_pruned0 = subset_matches.num_pruned0;  // of the kept keypoints
  full.num_pruned1 = subset_matches.num_pruned1;
  full.matches0.assign(kept0.full_size, -1);
  full.scores0.assign(kept0.full_size, 0.0f);
  const bool has_visibility = !subset_matches.visibility0.empty();
  if (has_visibility) {
    full.visibility0.assign(kept0.full_size, 0.0f);
    full.visibility1.assign(kept1.full_size, 0.0f);
  }
  for (size_t k = 0; k < kept0.indices.size(); ++k) {
    const int32_t i = kept0.indices[k];
    const int32_t j = subset_matches.matches0[k];
    SG_CHECK(j < static_cast<int32_t>(kept1.indices.size()), "keypoint budget: match to keypoint ", j, " of ",
             kept1.indices.size(), " kept in image 1");
    if (j >= 0) full.matches0[i] = kept1.indices[j];
    if (!subset_matches.scores0.empty()) full.scores0[i] = subset_matches.scores0[k];
    if (has_visibility) full.visibility0[i] = subset_matches.visibility0[k];
  }
  if (has_visibility) {
    for (size_t k = 0; k < kept1.indices.size() && k < subset_matches.visibility1.size(); ++k) {
      full.visibility1[kept1.indices[k]] = subset_matches.visibility1[k];
    }
  }
  return full;
}

}  // namespace sceneglue
