// `sceneglue extract` as a function: local features of every image of a
// folder tree (or an image list) into features.h5; resumes (images already in
// the output are skipped) and shards for cluster workers.
#pragma once

#include <memory>

#include "features/feature_extractor.h"

#include <cstddef>
#include <string>

#include "pipelines/option_vocabulary.h"
#include "storage/sharded_h5_writer.h"

namespace sceneglue {

struct ExtractOptions {
  std::string images;
  std::string image_list;
  ExtractorConf conf = ExtractorConf::kSift;
  std::string weights;
  int max_keypoints = 4096;
  int resize_max = -1;  // -1: the conf's default (sift 1600, superpoint_ms 1024)
  // sift: OpenCV's contrast threshold (a DoG peak must exceed it / octave layers);
  // -1: SiftOptions' 0.04. 0.02 matches COLMAP's peak_threshold 0.02 / 3 layers.
  double sift_contrast_threshold = -1;
  bool resize_force = false;
  bool exif = false;
  std::string out;
  size_t shard_size = ShardedWriterOptions{}.items_per_shard;
  std::string worker;  // "" (one process), "K/N" or "auto": util/worker_split.h

  void Check() const;
};
struct ExtractSummary {
  size_t images_in_output = 0;  // a worker: in its segments
  size_t images_extracted = 0;  // by this run
  double seconds = 0;
};

// The extractor `extract` uses for these options (conf, keypoints, resizing).
std::unique_ptr<FeatureExtractor> MakeExtractor(const ExtractOptions& options);

ExtractSummary RunExtract(const ExtractOptions& options);

}  // namespace sceneglue
