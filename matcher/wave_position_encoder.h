// Wave position encoder (official `wave_kenc`).
//
// The descriptor gives an amplitude A, the keypoint (normalised x, y, score)
// a phase theta >= 0, and the wave [A cos(theta); A sin(theta)] is merged back
// into the descriptor residually.
#pragma once

#include <torch/torch.h>

#include "matcher/folded_pointwise_chain.h"
#include "matcher/torch_utils.h"

namespace sceneglue {

class WavePositionEncoderImpl : public torch::nn::Module {
 public:
  // `channels` = C, hidden widths x_ratio*C (amplitude) and m_ratio*C (merge).
  WavePositionEncoderImpl(int64_t channels, int64_t x_ratio, int64_t m_ratio);

  struct Encoding {
    torch::Tensor amplitude;  // [B x C x N] A
    torch::Tensor phase;      // [B x C x N] theta >= 0
    torch::Tensor encoded;    // [B x C x N] descriptors + merge([A cos; A sin])
  };
  // descriptors [B x C x N], keypoints_with_score [B x 3 x N]; each map runs
  // in its parameters' dtype, `encoded` comes back in the descriptors' dtype.
  Encoding forward(const torch::Tensor& descriptors, const torch::Tensor& keypoints_with_score);

  // Inference in a low-precision `type` except the phase: normalised keypoint
  // coordinates keep 8 bits in bf16 (~0.4%, several pixels at 1,024 px), and
  // cos/sin of a phase of tens of radians magnify that; the phase map is a
  // 3 -> C/2 -> C MLP, cheap in float32.
  void ToInferencePrecision(torch::ScalarType type);

  // The fast engine's inference (no autograd, eval mode, CPU): each MLP's
  // BatchNorms folded into the maps before them and ReLUs in place
  // (FoldedPointwiseChain), the wave written in the merge map's dtype in two
  // passes. Off: the layer-by-layer reference.
  void SetFoldedInference(bool enabled) { folded_inference_ = enabled; }

 private:
  bool UsesFoldedMaps(const torch::Tensor& descriptors) const;

  bool folded_inference_ = false;
  FoldedPointwiseChain folded_x_proj_, folded_theta_proj_, folded_merge_;
  torch::nn::Sequential x_proj_{nullptr};
  torch::nn::Sequential theta_proj_{nullptr};
  torch::nn::Sequential merge_{nullptr};
};
TORCH_MODULE(WavePositionEncoder);

// Official keypoint normalisation: (k - [W/2, H/2]) / (0.7 * max(W, H)).
// keypoints [B x N x 2] (x, y) pixels -> [B x N x 2].
torch::Tensor NormalizeKeypoints(const torch::Tensor& keypoints, int64_t height, int64_t width);

}  // namespace sceneglue
