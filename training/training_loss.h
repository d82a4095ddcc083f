// The SceneGlue training loss.
#pragma once

#include <torch/torch.h>

namespace sceneglue {

struct LossTerms {
  torch::Tensor total;    // feature + alpha * scene
  torch::Tensor feature;  // mean NLL of the assignment over GT matches and dustbins
  torch::Tensor scene;    // mean BCE of the visibility probabilities
};

// The visibility targets of the BCE term. Per keypoint, one of
//   match:   1 when it has a GT match (ignored keypoints carry no loss);
//   overlap: 1 when it projects inside the other image unoccluded, matched or
//            not ("inside the overlap": geometry, not detector repeatability).
struct VisibilityTargets {
  torch::Tensor in_view0, in_view1;  // [B x M] / [B x N] float 0/1; undefined: the match label

  bool IsOverlap() const { return in_view0.defined(); }
};

// log_assignment [B x (M+1) x (N+1)], visibility0/1 [B x M] / [B x N],
// gt0 [B x M] / gt1 [B x N] int64 with >= 0 = match, -1 = unmatched (dustbin,
// invisible), -2 = ignored.
LossTerms SceneGlueLoss(const torch::Tensor& log_assignment, const torch::Tensor& visibility0,
                        const torch::Tensor& visibility1, const torch::Tensor& gt0, const torch::Tensor& gt1,
                        double alpha, const VisibilityTargets& targets = {});

// The scene term alone: mean BCE of visibility0/1 against the label `targets`
// chooses (also applied to the intermediate visibility that pruning uses).
torch::Tensor VisibilityLoss(const torch::Tensor& visibility0, const torch::Tensor& visibility1,
                             const torch::Tensor& gt0, const torch::Tensor& gt1, const VisibilityTargets& targets = {});

}  // namespace sceneglue
