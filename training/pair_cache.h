// Training / validation pairs generated once and kept as stacked tensors, on
// disk as safetensors (not committed) so reruns and resumes skip generation.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "training/training_pairs.h"

namespace sceneglue {

struct PairCache {
  torch::Tensor keypoints0, keypoints1;      // [P x K x 2]
  torch::Tensor scores0, scores1;            // [P x K]
  torch::Tensor descriptors0, descriptors1;  // [P x D x K] (channel-first, as the network takes them)
  torch::Tensor gt0, gt1;                    // [P x K] int64: match index, -1 dustbin, -2 ignored
  torch::Tensor in_view0, in_view1;          // [P x K] float 0/1: HomographyGroundTruth::in_view0/1
  int64_t height = 0, width = 0;

  int64_t Size() const { return keypoints0.defined() ? keypoints0.size(0) : 0; }
};

// Pair i uses image images[i % size] and seed hash(seed, i); generated with
// `threads` workers. `cache_path`: read when its metadata matches, else written.
// `generated` receives how many pairs were generated (0 when read from disk).
PairCache BuildPairCache(const std::vector<std::string>& images, int count, const TrainingPairOptions& options,
                         uint64_t seed, int threads, const std::string& cache_path, int* generated, bool quiet);

// What a cache of these inputs is keyed by (its file's "signature" metadata);
// a run's cache is reused only when this matches.
std::string PairCacheSignature(const std::vector<std::string>& images, int count, const TrainingPairOptions& options,
                               uint64_t seed);

// Reads any pair-cache file (BuildPairCache's or WriteRealPairCache's,
// training/real_pair_cache.h); `expected_width` x `expected_height` must be
// its frame (real caches record theirs). Errors name the file and field.
PairCache ReadPairCacheFile(const std::string& path, int64_t expected_width, int64_t expected_height);

// The caches' pairs in order (same keypoint count, descriptor size and frame;
// empty caches are skipped).
PairCache ConcatPairCaches(const std::vector<const PairCache*>& caches);

// The pairs of `base` followed by those of `extra` (same keypoint count and
// descriptor size). When `extra_share` lies in (0, 1), the extra pairs are
// repeated or cut (in order) to make that share of the result; 1 keeps only
// the extra pairs; 0 returns base.
PairCache MixPairCaches(const PairCache& base, const PairCache& extra, double extra_share);

}  // namespace sceneglue
