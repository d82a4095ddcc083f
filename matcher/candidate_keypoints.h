// Pair-adaptive keypoint selection: a cheap first pass over all keypoints of a
// pair decides which of them the network sees. Each keypoint's best descriptor
// similarity to the other image says whether it can have a partner there; the
// `budget` keypoints per image with the highest best similarity are kept, and,
// with `min_similarity`, none below it, so a pair that overlaps little gives
// the network fewer keypoints (its cost grows with about N^2). Unlike the
// per-image budget (features/keypoint_budget.h: the strongest keypoints,
// whatever the other image shows) the choice depends on the pair. Torch-free
// interface; the similarity runs as tiled GEMMs (bf16 where native).
#pragma once

#include <cstddef>
#include <vector>

#include "features/image_features.h"
#include "features/keypoint_budget.h"

namespace sceneglue {

// Rows of image 0 per similarity tile: the tile [rows x N1] float32 stays
// within a few tens of MB at COLMAP's 8,192 keypoints.
constexpr int kCandidateTileRows = 1024;

struct CandidateSelectionOptions {
  size_t budget = 0;          // most keypoints per image (0: no cap)
  double min_similarity = 0;  // keypoints whose best similarity (cosine of unit descriptors) is below are left out
  bool bf16 = true;           // the similarity GEMM in bf16 where the CPU runs it natively (libtorch's threads)
  // > 0: from the same GEMM, mutual nearest neighbours passing this Lowe ratio
  // (on descriptor distances, as COLMAP's and HLoc's nn + ratio), returned for
  // the keypoints the selection leaves out: a pair's matches among them, which
  // the network does not see.
  double nn_ratio = 0;

  void Check() const;
};

struct CandidateSelection {
  KeptKeypoints kept0, kept1;
  // Each keypoint's best similarity to the other image, [N0] and [N1].
  std::vector<float> best_similarity0, best_similarity1;
  // With nn_ratio > 0: [N0] the mutual nearest neighbour in image 1 passing
  // the ratio where neither keypoint is kept (else -1); its similarity is best_similarity0.
  std::vector<int32_t> left_out_matches0;
};

// `matches` (of the kept keypoints, mapped to the full images) with the
// selection's nn matches added where neither keypoint has a match yet; their
// score is (1 + similarity) / 2 as nn matching gives (matcher/nn_matcher.h).
void AddLeftOutMatches(const CandidateSelection& selection, PairMatches& matches);

// Descriptors must be L2-normalised and of one dimension in both images.
CandidateSelection SelectCandidateKeypoints(const ImageFeatures& features0, const ImageFeatures& features1,
                                            const CandidateSelectionOptions& options);

// The keypoints of one image kept by a selection score (higher first, ties by
// lower index), at most `budget` (0: no cap) and none below `min_score`.
KeptKeypoints KeepHighestScores(const std::vector<float>& scores, size_t budget, double min_score);

}  // namespace sceneglue
