// Image pairs to match, generated the ways HLoc and COLMAP users need:
// exhaustive, sequential (video), from a model's covisibility and from poses.
// Every generator returns pairs without self pairs or symmetric duplicates.
#pragma once

#include <string>
#include <vector>

#include "pairs/pair_file.h"
#include "scene/reconstruction.h"

namespace sceneglue {

// All (i < j) pairs of `names`, in list order.
std::vector<ImagePair> ExhaustivePairs(const std::vector<std::string>& names);
// Every query with every reference (query, reference), skipping equal names.
std::vector<ImagePair> ExhaustivePairs(const std::vector<std::string>& queries,
                                       const std::vector<std::string>& references);

struct SequentialPairsOptions {
  int overlap = 10;                // each image with the next `overlap` images
  bool quadratic_overlap = false;  // COLMAP's option: also images i + 2^k, k < overlap
  void Check() const;
};
// `names` in capture order (sorted file names of a video).
std::vector<ImagePair> SequentialPairs(const std::vector<std::string>& names, const SequentialPairsOptions& options);

// For each image of the model (or each of `queries` when given), the
// `num_matched` images sharing the most 3D points with it (HLoc's
// pairs_from_covisibility). Ties broken by image id.
std::vector<ImagePair> CovisibilityPairs(const Reconstruction& model, int num_matched);

struct PosePairsOptions {
  int num_matched = 10;
  double max_angle_degrees = 30.0;  // viewing-direction difference
  void Check() const;
};
// For each image, the nearest camera centres whose optical axes differ by at
// most max_angle_degrees (HLoc's pairs_from_poses).
std::vector<ImagePair> PosePairs(const Reconstruction& model, const PosePairsOptions& options);

// Concatenation without self pairs and symmetric duplicates (first kept).
std::vector<ImagePair> MergePairs(const std::vector<std::vector<ImagePair>>& lists);

}  // namespace sceneglue
