// The interface of one transformer block over both images' keypoints, so the
// scene-token transformer can stack parallel (official) or serial blocks.
#pragma once

#include <torch/torch.h>

#include <string>
#include <utility>

#include "matcher/torch_utils.h"

namespace sceneglue {

class AttentionBlock : public torch::nn::Module {
 public:
  // x0 [B x C x N0], x1 [B x C x N1] -> updated (x0, x1), same shapes.
  virtual std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x0, const torch::Tensor& x1,
                                                          const Recorder& recorder, const std::string& prefix) = 0;

  // > 0: without gradients, attention runs over blocks of this many queries
  // (MultiHeadAttention's tile_rows); 0: the whole similarity at once.
  void SetAttentionTileRows(int64_t rows) { attention_tile_rows_ = rows; }

 protected:
  // The tile for this call: 0 whenever autograd records (training keeps the untiled graph).
  int64_t AttentionTileRows() const { return torch::GradMode::is_enabled() ? 0 : attention_tile_rows_; }

 private:
  int64_t attention_tile_rows_ = 0;
};

// The official q/k/v projections (`proj.0/1/2`): 1x1 convolutions C -> C.
torch::nn::ModuleList QueryKeyValueProjections(int64_t channels);

// The residual MLP over [state, messages...] (official `mlp`):
// (parts * C) -> hidden -> C with LayerNorm over channels and GELU.
torch::nn::Sequential ResidualMlp(int64_t parts, int64_t channels, int64_t hidden);

// softmax_m(q·k * scale) · v for heads-split tensors:
// query [B x D x H x N], key/value [B x D x H x M] -> [B x D x H x N].
// tile_rows > 0 and < N: computed over blocks of tile_rows queries, so the
// [B x H x N x M] similarity never exists whole (each query's row is
// independent: the same result, a fraction of the memory), by
// FusedMultiHeadAttention where it applies (CPU, no autograd).
torch::Tensor MultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value,
                                 double scale, int64_t tile_rows = 0);

// Both directions of one shared cross similarity s = q0·k1 * scale:
// (softmax_N1(s) · v1 [B x D x H x N0], softmax_N0(s)ᵀ · v0 [B x D x H x N1]).
// Inference (tile_rows > 0): FusedBidirectionalAttention where it applies,
// else two tiled attentions; training (0): one similarity, two softmaxes.
std::pair<torch::Tensor, torch::Tensor> BidirectionalAttention(const torch::Tensor& query0, const torch::Tensor& key1,
                                                               const torch::Tensor& value0, const torch::Tensor& value1,
                                                               double scale, int64_t tile_rows = 0);

// The same in libtorch ops only (einsum, softmax), tiled as above: the
// reference the fused kernel is tested against.
torch::Tensor MultiHeadAttentionLibtorch(const torch::Tensor& query, const torch::Tensor& key,
                                         const torch::Tensor& value, double scale, int64_t tile_rows = 0);

}  // namespace sceneglue
