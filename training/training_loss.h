// The SceneGlue training loss.
#pragma once

#include <torch/torch.h>

namespace sceneglue {

struct LossTerms {
  torch::Tensor total;    // feature + alpha * scene
  torch::Tensor feature;  // mean NLL of the assignment over GT matches and dustbins
  torch::Tensor scene;    // mean BCE of the visibility probabilities
};

// log_assignment [B x (M+1) x (N+1)], visibility0/1 [B x M] / [B x N],
// gt0 [B x M] / gt1 [B x N] int64 with >= 0 = match, -1 = unmatched (dustbin,
// invisible), -2 = ignored. Visibility label: 1 when the keypoint has a GT match.
LossTerms SceneGlueLoss(const torch::Tensor& log_assignment, const torch::Tensor& visibility0,
                        const torch::Tensor& visibility1, const torch::Tensor& gt0, const torch::Tensor& gt1,
                        double alpha);

}  // namespace sceneglue
