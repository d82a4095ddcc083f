// Visibility Transformer (official `group_decoder_sf`).
//
// The two scene tokens are refined by a token-mixing and a channel-mixing MLP;
// every keypoint then queries the tokens (softmax over the 2 tokens) and a
// small head classifies each keypoint: channel 0 of its 2-way softmax is the
// visibility probability. The visibility branch does not feed the matching.
#pragma once

#include <torch/torch.h>

#include <string>

#include "matcher/torch_utils.h"

namespace sceneglue {

// Two-layer pointwise MLP with GELU, children `fc1` / `fc2` (official `Mlp`).
class PointwiseMlpImpl : public torch::nn::Module {
 public:
  PointwiseMlpImpl(int64_t in_channels, int64_t hidden_channels, int64_t out_channels);
  torch::Tensor forward(const torch::Tensor& x);  // [B x in x N] -> [B x out x N]

 private:
  torch::nn::Conv1d fc1_{nullptr};
  torch::nn::Conv1d fc2_{nullptr};
};
TORCH_MODULE(PointwiseMlp);

class VisibilityTransformerImpl : public torch::nn::Module {
 public:
  VisibilityTransformerImpl(int64_t channels, int64_t num_heads, int64_t num_tokens);

  // scene_tokens [B x C x T], descriptors [B x C x N] -> visibility [B x N].
  // Records decoder_* tensors and visibility with `suffix` appended.
  torch::Tensor forward(const torch::Tensor& scene_tokens, const torch::Tensor& descriptors,
                        const Recorder& recorder = {}, const std::string& suffix = "");

  // > 0: without gradients, the keypoints' attention to the scene tokens
  // runs in tiles of this many queries by the fast engine's fused kernel
  // (MultiHeadAttention's tile_rows); 0: libtorch's ops (the reference).
  void SetAttentionTileRows(int64_t rows) { attention_tile_rows_ = rows; }

 private:
  int64_t attention_tile_rows_ = 0;
  int64_t num_heads_;
  double scale_;  // head_dim^-0.5 (unlike the blocks)
  torch::nn::Conv1d merge_{nullptr};
  torch::nn::ModuleList proj_{nullptr};
  torch::nn::Sequential mlp_{nullptr};
  TransLN norm0_{nullptr};
  TransLN norm1_{nullptr};
  torch::nn::Sequential grouping_{nullptr};
  PointwiseMlp mlp_s_{nullptr};  // token mixing: the T tokens act as channels
  PointwiseMlp mlp_c_{nullptr};  // channel mixing
};
TORCH_MODULE(VisibilityTransformer);

}  // namespace sceneglue
