#include "pipelines/pair_group_matching.h"

#include "util/error.h"
#include "util/parallel_for.h"

namespace sceneglue {
namespace {

constexpr size_t kPairsPerParallelWorker = 4;

}  // namespace

size_t PairGroupSize(int parallel_pairs) {
  SG_CHECK(parallel_pairs >= 1, "parallel pairs must be >= 1, got ", parallel_pairs);
  return static_cast<size_t>(parallel_pairs) * kPairsPerParallelWorker;
}

std::vector<PairMatches> MatchPairGroup(const std::vector<LoadedPair>& group, int parallel_pairs,
                                        const PairMatcher& match_pair) {
  SG_CHECK(parallel_pairs >= 1, "parallel pairs must be >= 1, got ", parallel_pairs);
  std::vector<PairMatches> results(group.size());
  auto match_one = [&](size_t k) {
    const LoadedPair& pair = group[k];
    SG_CHECK(pair.features0 && pair.features1, "pair ", pair.names.first, " ", pair.names.second,
             ": features not loaded");
    try {
      results[k] = match_pair(*pair.features0, *pair.features1);
    } catch (const Error& e) {
      SG_THROW("pair ", pair.names.first, " ", pair.names.second, ": ", e.what());
    }
  };
  if (parallel_pairs > 1 && group.size() > 1) {
    ParallelFor(group.size(), parallel_pairs, match_one);
  } else {
    for (size_t k = 0; k < group.size(); ++k) match_one(k);
  }
  return results;
}

}  // namespace sceneglue
