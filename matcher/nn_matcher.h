// Nearest-neighbour descriptor matching (HLoc's NN-mutual / NN-ratio confs).
// Torch-free: brute force on L2-normalised descriptors through OpenCV's gemm,
// or approximate through OpenCV's FLANN.
#pragma once

#include "features/image_features.h"

namespace sceneglue {

struct NearestNeighborOptions {
  bool mutual_check = true;
  double ratio_threshold = 0.0;     // Lowe ratio on distances; 0 disables (HLoc NN-ratio: 0.8)
  double distance_threshold = 0.0;  // max L2 distance of unit descriptors; 0 disables (HLoc: 0.7 for NN-mutual-dist)
  // Approximate search with OpenCV's FLANN k-d trees instead of brute force,
  // for large keypoint sets: O(N log N) instead of O(N0 * N1).
  bool use_flann = false;
  int flann_trees = 4;
  int flann_checks = 64;  // leaves visited per query: accuracy vs speed

  void Check() const;
};

// Descriptors must be L2-normalised; L2 distance is sqrt(2 - 2 sim).
// scores0 = (1 + similarity) / 2 of each kept match, 0 elsewhere.
PairMatches MatchNearestNeighbor(const ImageFeatures& features0, const ImageFeatures& features1,
                                 const NearestNeighborOptions& options);

}  // namespace sceneglue
