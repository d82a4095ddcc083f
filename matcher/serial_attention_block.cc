#include "matcher/serial_attention_block.h"

#include <cmath>

namespace sceneglue {

AttentionalPropagationImpl::AttentionalPropagationImpl(int64_t channels, int64_t num_heads, int64_t mlp_ratio)
    : num_heads_(num_heads), scale_(1.0 / std::sqrt(static_cast<double>(channels))) {
  merge_ = register_module("merge", PointwiseConv(channels, channels));
  proj_ = register_module("proj", QueryKeyValueProjections(channels));
  mlp_ = register_module("mlp", ResidualMlp(2, channels, mlp_ratio * channels));
}

torch::Tensor AttentionalPropagationImpl::forward(const torch::Tensor& x, const torch::Tensor& source) {
  const int64_t batch = x.size(0), channels = x.size(1), n = x.size(2);
  // The residual stream may be float32 (ResidualStreamType); the maps run in the weights' type.
  const torch::ScalarType compute = merge_->weight.scalar_type();
  const torch::Tensor xc = x.to(compute), sc = source.to(compute);
  const torch::Tensor query = SplitHeads(proj_->ptr<torch::nn::Conv1dImpl>(0)->forward(xc), num_heads_);
  const torch::Tensor key = SplitHeads(proj_->ptr<torch::nn::Conv1dImpl>(1)->forward(sc), num_heads_);
  const torch::Tensor value = SplitHeads(proj_->ptr<torch::nn::Conv1dImpl>(2)->forward(sc), num_heads_);
  const torch::Tensor message =
      merge_->forward(MultiHeadAttention(query, key, value, scale_).reshape({batch, channels, n}));  // [B x C x N]
  return x + mlp_->forward(torch::cat({xc, message}, 1)).to(x.scalar_type());
}

SerialAttentionBlockImpl::SerialAttentionBlockImpl(int64_t channels, int64_t num_heads, int64_t mlp_ratio) {
  self_attn_ = register_module("self_attn", AttentionalPropagation(channels, num_heads, mlp_ratio));
  cross_attn_ = register_module("cross_attn", AttentionalPropagation(channels, num_heads, mlp_ratio));
}

std::pair<torch::Tensor, torch::Tensor> SerialAttentionBlockImpl::forward(const torch::Tensor& x0,
                                                                          const torch::Tensor& x1,
                                                                          const Recorder& recorder,
                                                                          const std::string& prefix) {
  const torch::Tensor s0 = self_attn_->forward(x0, x0);
  const torch::Tensor s1 = self_attn_->forward(x1, x1);
  recorder.Record(prefix + "self_state0", s0);
  recorder.Record(prefix + "self_state1", s1);
  // Both cross updates read the self-updated states of the other image.
  return {cross_attn_->forward(s0, s1), cross_attn_->forward(s1, s0)};
}

}  // namespace sceneglue
