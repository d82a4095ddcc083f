// `sceneglue eval homography` and `eval homography-dataset` as functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sceneglue {

struct EvalDatasetOptions {
  std::string dataset, features, matches, write_pairs;
  double threshold_px = 3.0;
  double ransac_px = 3.0;
  double corner_px = 5.0;  // "pair solved" when the mean corner error is below this

  void Check() const;
};

struct EvalHomographyOptions {
  std::string images, split, matcher = "nn", weights, precision = "auto", out, sampler = "narrow";
  int num_pairs = 100;
  uint64_t seed = 0;
  double match_threshold = -1;              // SceneGlue; < 0: the weights' config
  double prune_visibility = 0;              // SceneGlue visibility-guided pruning; 0: off
  std::string prune_signal = "assignment";  // what it thresholds: visibility | assignment
  int max_keypoints = 512;
  bool rendered = false;  // rendered 3D pairs (training/rendered_training_pairs.h) instead of homographies
  double ratio = 0.8;
  double threshold_px = 3.0;
  double auc_px = 10.0;
  double ransac_px = 3.0;

  void Check() const;
};

void RunEvalDataset(const EvalDatasetOptions& o);
void RunEvalHomography(const EvalHomographyOptions& o);

}  // namespace sceneglue
