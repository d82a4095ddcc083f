// The extract and match steps as functions, shared by their own subcommands
// and by the pipelines (sfm, demo, triangulate). Both resume: items already
// in the output file are skipped.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "features/image_features.h"
#include "storage/sharded_h5_writer.h"

namespace sceneglue {

struct ExtractOptions {
  std::string images;
  std::string image_list;
  std::string conf = "sift";
  std::string weights;
  int max_keypoints = 4096;
  int resize_max = -1;  // -1: the conf's default (sift 1600, superpoint_ms 1024)
  bool resize_force = false;
  bool exif = false;
  std::string out;
  size_t shard_size = ShardedWriterOptions{}.items_per_shard;
  std::string worker;  // "" (one process), "K/N" or "auto": util/worker_split.h
};
// Returns the number of images in the output file (a worker: in its segments).
size_t ExtractFeatures(const ExtractOptions& options);

constexpr size_t kFeatureCacheImages = 64;

struct MatchOptions {
  std::string pairs, features, features_ref, matcher = "sceneglue", weights, out;
  std::string precision = "auto";
  double match_threshold = -1;
  double ratio = 0.0, distance = 0.0;
  bool no_mutual = false;
  bool flann = false;
  int threads = 0;  // SceneGlue intra-op threads; 0: automatic (util/thread_count.h)
  std::string worker;  // "" (one process), "K/N" or "auto": util/worker_split.h
  size_t cache_images = kFeatureCacheImages;
  size_t shard_size = ShardedWriterOptions{}.items_per_shard;
};
// Returns the number of pairs in the output file (a worker: in its segments).
size_t MatchPairs(const MatchOptions& options);
// What the matches depend on (matcher, weights, thresholds), stored in the output.
std::string MatchOptionsSignature(const MatchOptions& options);

// The matcher `options` describe (SceneGlue with its weights, or nn).
using PairMatcher = std::function<PairMatches(const ImageFeatures&, const ImageFeatures&)>;
PairMatcher MakePairMatcher(const MatchOptions& options);

}  // namespace sceneglue
