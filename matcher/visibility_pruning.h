// Visibility-guided pruning (issue #15, beyond the paper; opt-in): after the
// first blocks of the scene-token transformer, SceneGlue's own visibility
// decoder is run on the intermediate features, and keypoints it calls
// invisible (occluded or out of view: they cannot match) leave the remaining
// blocks, the final decoder and the Sinkhorn; they come back unmatched. The
// attention and Sinkhorn costs are quadratic, so dropping a share p of both
// images' keypoints cuts those stages to (1-p)^2. Torch-free.
#pragma once

#include "util/error.h"

namespace sceneglue {

struct VisibilityPruningOptions {
  // Keep keypoints whose intermediate visibility is at least this; 0: off.
  double min_visibility = 0.0;
  // Blocks run on all keypoints first, as a share of the depth (rounded up, at least 1).
  double after_depth_fraction = 0.5;
  // Never keep fewer than this share of an image's keypoints (the most visible ones).
  double min_keep_fraction = 0.25;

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

}  // namespace sceneglue
