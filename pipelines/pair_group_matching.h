// Matching a group of image pairs whose features are already loaded, several
// pairs at once: shared by `match` (pair files) and `colmap-match` (databases).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "features/image_features.h"
#include "pairs/pair_file.h"
#include "pipelines/match.h"

namespace sceneglue {

// The features of one pair, as the caller's (not thread-safe) cache gave them.
struct LoadedPair {
  ImagePair names;
  std::shared_ptr<const ImageFeatures> features0, features1;
};

// Pairs per group: parallel_pairs workers with a few pairs each, so uneven
// pair sizes even out before the group is written.
size_t PairGroupSize(int parallel_pairs);

// Matches every pair of `group`, `parallel_pairs` at a time (1: in order on
// the calling thread); results in group order. A matcher error is rethrown
// naming its pair.
std::vector<PairMatches> MatchPairGroup(const std::vector<LoadedPair>& group, int parallel_pairs,
                                        const PairMatcher& match_pair);

}  // namespace sceneglue
