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

// Real pairs' keypoints the geometry leaves unlabelled (kGtIgnored in the
// caches), relabelled for training when --real-ignored-weight > 0: most of
// them have no partner (a track covers ~5% of the keypoints), and leaving
// them out of the loss lets the network match them freely, which the
// validation found lowers precision.
constexpr int64_t kGtWeakUnmatched = -3;

// log_assignment [B x (M+1) x (N+1)], visibility0/1 [B x M] / [B x N],
// gt0 [B x M] / gt1 [B x N] int64 with >= 0 = match, -1 = unmatched (dustbin,
// invisible), -2 = ignored, -3 = weakly unmatched (the dustbin term with
// weight `weak_unmatched_weight`; no visibility term).
LossTerms SceneGlueLoss(const torch::Tensor& log_assignment, const torch::Tensor& visibility0,
                        const torch::Tensor& visibility1, const torch::Tensor& gt0, const torch::Tensor& gt1,
                        double alpha, const VisibilityTargets& targets = {}, double weak_unmatched_weight = 0);

// The scene term alone: mean BCE of visibility0/1 against the label `targets`
// chooses (also applied to the intermediate visibility that pruning uses).
torch::Tensor VisibilityLoss(const torch::Tensor& visibility0, const torch::Tensor& visibility1,
                             const torch::Tensor& gt0, const torch::Tensor& gt1, const VisibilityTargets& targets = {});

}  // namespace sceneglue
