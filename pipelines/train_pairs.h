// `sceneglue train-pairs`: real multi-view training pairs labelled by a
// reconstruction made with a classic matcher (training/real_pair_labels.h),
// written as a pair-cache file that `train --real-pairs` mixes in, plus a JSON
// report with the label counts and, given GT cameras, the label quality.
#pragma once

#include <cstddef>
#include <string>

#include "training/real_label_quality.h"
#include "training/real_pair_labels.h"
#include "training/real_pair_sampling.h"

namespace sceneglue {

struct TrainPairsOptions {
  std::string model;     // COLMAP model folder (cameras, images, points3D)
  std::string features;  // the features.h5 the model's points2D came from
  std::string out;       // pair-cache file (.safetensors)
  std::string report;    // JSON report (default: out + ".json")
  size_t max_pairs = 0;  // > 0: at most this many pairs, chosen by `sampling`
  RealPairSampling sampling = RealPairSampling::kOverlapBins;
  OverlapSamplingOptions overlap;
  // Label these features instead of the model's (e.g. the extraction users
  // match: 2,048 SIFT at 1,024 px): the model's 3D points are attached to
  // their keypoints within attach_radius_px (training frame pixels) of each
  // observation (training/keypoint_attachment.h). Empty: the model's features.
  std::string attach_features;
  double attach_radius_px = 1.5;
  // Image root: images with fewer than labels.num_keypoints keypoints are
  // topped up with random ones described there (as the generated pairs are);
  // empty: pairs with such an image are skipped.
  std::string images;
  // GT cameras for the label-quality figure (one of them, optional).
  std::string gt_strecha;  // folder of Strecha <image>.camera files
  std::string gt_model;    // COLMAP model with the true cameras
  RealPairLabelOptions labels;
  RealLabelQualityOptions quality;
  int width = 640, height = 480;  // the training frame (train's defaults)
  int threads = 0;

  void Check() const;
};

struct TrainPairsSummary {
  size_t num_covisible_pairs = 0;                              // with >= min_shared_points
  size_t num_pairs = 0;                                        // written
  size_t num_skipped = 0;                                      // an image had fewer than num_keypoints keypoints
  size_t num_topped_up_images = 0;                             // images given random keypoints to reach num_keypoints
  size_t num_matches = 0, num_unmatched = 0, num_ignored = 0;  // over both images of every pair
  size_t num_unmatched_out_of_view = 0;
  size_t num_observations = 0, num_attached = 0;  // with attach_features: 3D point observations, attached ones
  bool has_quality = false;
  RealLabelQuality quality;
  double seconds = 0;
};

TrainPairsSummary RunTrainPairs(const TrainPairsOptions& options);

}  // namespace sceneglue
