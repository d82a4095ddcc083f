// Visibility-guided pruning (issue #15, beyond the paper; opt-in): after the
// first blocks of the scene-token transformer, keypoints that cannot match
// leave the remaining blocks, the final decoder and the Sinkhorn; they come
// back unmatched. The attention and Sinkhorn costs are quadratic, so dropping
// a share p of both images' keypoints cuts those stages to (1-p)^2. What
// decides (PruningSignal) is either SceneGlue's own visibility decoder on the
// intermediate features, or a provisional assignment: the final projection of
// the intermediate features and the dual softmax of their similarities.
// Torch-free.
#pragma once

#include <string>
#include <vector>

#include "util/error.h"

namespace sceneglue {

enum class PruningSignal {
  // The visibility decoder on the features after the split ("visible in the
  // other view"); as weak as the decoder is trained (docs/BENCHMARKS.md).
  kVisibility,
  // max_j P_ij of the dual softmax P = softmax_rows(S) * softmax_columns(S)
  // of S = final_proj(x0)^T final_proj(x1) / sqrt(C) on the features after the
  // split: "keypoint i has a partner that also prefers it". No dustbin: the
  // intermediate similarities sit far below the trained dustbin score.
  kAssignment,
};

std::vector<std::string> PruningSignalNames();  // "visibility", "assignment"
// Throws naming the choices and `context` (e.g. the option).
PruningSignal ParsePruningSignal(const std::string& name, const std::string& context);

struct VisibilityPruningOptions {
  // Keep keypoints whose signal (below) is at least this; 0: off.
  double min_visibility = 0.0;
  // Blocks run on all keypoints first, as a share of the depth (rounded up, at least 1).
  double after_depth_fraction = 0.5;
  // Never keep fewer than this share of an image's keypoints (the most visible ones).
  double min_keep_fraction = 0.25;
  PruningSignal signal = PruningSignal::kAssignment;

  bool Enabled() const { return min_visibility > 0.0; }
  void Check() const {
    SG_CHECK(min_visibility >= 0.0 && min_visibility < 1.0,
             "visibility pruning: min_visibility must lie in [0, 1) (0: off), got ", min_visibility);
    SG_CHECK(after_depth_fraction > 0.0 && after_depth_fraction < 1.0,
             "visibility pruning: after_depth_fraction must lie in (0, 1), got ", after_depth_fraction);
    SG_CHECK(min_keep_fraction > 0.0 && min_keep_fraction <= 1.0,
             "visibility pruning: min_keep_fraction must lie in (0, 1], got ", min_keep_fraction);
  }
};

// The options of a threshold and a signal name as the commands take them
// (--prune-visibility, --prune-signal), checked; errors name `context`.
VisibilityPruningOptions CheckedPruningOptions(double min_visibility, const std::string& signal,
                                               const std::string& context);

}  // namespace sceneglue
