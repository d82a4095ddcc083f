// The MLP keypoint encoder (SuperGlue's `kenc`), the paper's ablation
// baseline for the Wave position encoder: descriptor + MLP(x, y, score).
#pragma once

#include <torch/torch.h>

#include <vector>

namespace sceneglue {

class KeypointMlpEncoderImpl : public torch::nn::Module {
 public:
  // Layers 3 -> hidden[0] -> ... -> channels; BatchNorm + ReLU between.
  KeypointMlpEncoderImpl(int64_t channels, const std::vector<int>& hidden);
  // descriptors [B x C x N], keypoints_with_score [B x 3 x N] -> [B x C x N].
  torch::Tensor forward(const torch::Tensor& descriptors, const torch::Tensor& keypoints_with_score);

 private:
  torch::nn::Sequential encoder_{nullptr};
};
TORCH_MODULE(KeypointMlpEncoder);

}  // namespace sceneglue
