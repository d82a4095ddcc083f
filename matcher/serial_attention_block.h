// A serial attention block (the paper's ablation baseline, SuperGlue-style):
// self-attention updates each image, then cross-attention between the
// updated images, each with its own projections and MLP. The official
// parallel block computes both messages from the same state instead.
#pragma once

#include <torch/torch.h>

#include <string>
#include <utility>

#include "matcher/attention_block.h"
#include "matcher/torch_utils.h"

namespace sceneglue {

// x <- x + MLP([x, attention(x -> source)]), q/k/v/merge 1x1 convolutions.
class AttentionalPropagationImpl : public torch::nn::Module {
 public:
  AttentionalPropagationImpl(int64_t channels, int64_t num_heads, int64_t mlp_ratio);
  // x [B x C x N], source [B x C x M] -> [B x C x N].
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& source);

 private:
  int64_t num_heads_;
  double scale_;  // 1/sqrt(C), as in the parallel block
  torch::nn::Conv1d merge_{nullptr};
  torch::nn::ModuleList proj_{nullptr};  // 0: query, 1: key, 2: value
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(AttentionalPropagation);

class SerialAttentionBlockImpl : public AttentionBlock {
 public:
  SerialAttentionBlockImpl(int64_t channels, int64_t num_heads, int64_t mlp_ratio);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x0, const torch::Tensor& x1,
                                                  const Recorder& recorder = {},
                                                  const std::string& prefix = "") override;

 private:
  AttentionalPropagation self_attn_{nullptr};
  AttentionalPropagation cross_attn_{nullptr};
};
TORCH_MODULE(SerialAttentionBlock);

}  // namespace sceneglue
