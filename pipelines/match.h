// `sceneglue match` as a function: the pairs of a pair file matched with
// SceneGlue or nearest neighbours into matches.h5; resumes (pairs already in
// the output are skipped) and shards for cluster workers.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "features/image_features.h"
#include "pipelines/option_vocabulary.h"
#include "storage/sharded_h5_writer.h"

namespace sceneglue {

constexpr size_t kFeatureCacheImages = 64;
// The adaptive defaults of colmap-match and sfm (issue #30, docs/BENCHMARKS.md
// "Pair-adaptive keypoints"): per pair, the 2,048 keypoints per image with the
// best descriptor similarity to the other image go to SceneGlue, the others are
// matched by mutual nn at ratio 0.85 from the same GEMM. On sacre_coeur and
// fountain-P11 (COLMAP's SIFT) this gives more points than COLMAP's matching in
// 1.1-1.3x its time; the network on all keypoints took ~8x.
constexpr size_t kAdaptiveKeypointBudget = 2048;
constexpr double kAdaptiveCandidateNnRatio = 0.85;
constexpr int kMaxParallelPairs = 256;  // MatchOptions::parallel_pairs

struct MatchOptions {
  std::string pairs, features, features_ref, weights, out;
  MatcherKind matcher = MatcherKind::kSceneGlue;
  PrecisionChoice precision = PrecisionChoice::kAuto;
  double match_threshold = -1;
  double ratio = 0.0, distance = 0.0;
  bool no_mutual = false;
  bool flann = false;
  int threads = 0;                // SceneGlue intra-op threads; 0: automatic (util/thread_count.h)
  std::string engine = "fast";    // SceneGlue inference engine: fast | reference (SceneGlueMatcherOptions::engine)
  double prune_visibility = 0.0;  // > 0: SceneGlue visibility-guided pruning (matcher/visibility_pruning.h)
  std::string prune_signal = "assignment";  // what it thresholds: visibility | assignment
  size_t keypoint_budget = 0;               // > 0: match at most this many keypoints per image
  // Which keypoints a budget keeps: strongest (each image's own, features/keypoint_budget.h) or
  // candidates (per pair, those with the best descriptor similarity to the other image,
  // matcher/candidate_keypoints.h; with candidate_min_similarity also fewer where the pair overlaps little).
  KeypointSelection keypoint_selection = KeypointSelection::kStrongest;
  double candidate_min_similarity = 0.0;
  // candidates, > 0: the keypoints left out are matched by mutual nn with this ratio (from the same GEMM).
  // Both candidate_* options apply to keypoint_selection candidates only (strongest ignores them).
  // SceneGlue only: the nn matcher ignores keypoint_selection candidates (it matches all keypoints).
  double candidate_nn_ratio = 0.0;

  // colmap-match's and sfm's defaults (kAdaptive... above).
  void UseAdaptiveKeypoints() {
    keypoint_budget = kAdaptiveKeypointBudget;
    keypoint_selection = KeypointSelection::kCandidates;
    candidate_nn_ratio = kAdaptiveCandidateNnRatio;
  }
  // Pairs matched at once, each on threads / parallel_pairs intra-op threads.
  // 1 (default): one pair at a time on all threads; on the 2-core VM two pairs
  // side by side are no faster since the fused kernels (docs/BENCHMARKS.md),
  // where intra-op threading scales worse (many cores) they can be.
  int parallel_pairs = 1;
  std::string worker;  // "" (one process), "K/N" or "auto": util/worker_split.h
  size_t cache_images = kFeatureCacheImages;
  size_t shard_size = ShardedWriterOptions{}.items_per_shard;

  void Check() const;
};
struct MatchSummary {
  size_t pairs_in_output = 0;  // a worker: in its segments
  size_t pairs_matched = 0;    // by this run
  size_t matches = 0;          // of the pairs matched by this run
  double seconds = 0;
  size_t keypoints = 0;         // both images of every pair matched by this run
  size_t pruned_keypoints = 0;  // of those, left out by SceneGlue's visibility pruning
};

MatchSummary RunMatch(const MatchOptions& options);
// What the matches depend on (matcher, weights, thresholds), stored in the output.
std::string MatchOptionsSignature(const MatchOptions& options);

// The matcher `options` describe (SceneGlue with its weights, or nn).
using PairMatcher = std::function<PairMatches(const ImageFeatures&, const ImageFeatures&)>;
PairMatcher MakePairMatcher(const MatchOptions& options);

}  // namespace sceneglue
