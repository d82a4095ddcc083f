#include "matcher/parallel_attention_block.h"

#include <cmath>

namespace sceneglue {

ParallelAttentionBlockImpl::ParallelAttentionBlockImpl(int64_t channels, int64_t num_heads,
                                                       int64_t mlp_ratio)
    : num_heads_(num_heads), scale_(1.0 / std::sqrt(static_cast<double>(channels))) {
  merge_ = register_module("merge", PointwiseConv(channels, channels));
  proj_ = register_module("proj", QueryKeyValueProjections(channels));
  mlp_ = register_module("mlp", ResidualMlp(3, channels, mlp_ratio * channels));
}

std::pair<torch::Tensor, torch::Tensor> ParallelAttentionBlockImpl::forward(
    const torch::Tensor& x0, const torch::Tensor& x1, const Recorder& recorder,
    const std::string& prefix) {
  const int64_t batch = x0.size(0);
  const int64_t channels = x0.size(1);
  const int64_t n0 = x0.size(2);
  const int64_t n1 = x1.size(2);
  const std::vector<int64_t> split = {n0, n1};

  // The three projections of both images as one map: [B x 3C x (N0+N1)].
  std::vector<torch::Tensor> weights, biases;
  for (size_t i = 0; i < 3; ++i) {
    auto conv = proj_->ptr<torch::nn::Conv1dImpl>(i);
    weights.push_back(conv->weight);
    biases.push_back(conv->bias);
  }
  // The state of both images in the weights' type (the residual stream may be
  // float32: ResidualStreamType).
  const torch::Tensor x01 = torch::cat({x0, x1}, 2).to(merge_->weight.scalar_type());  // [B x C x (N0+N1)]
  const std::vector<torch::Tensor> qkv =
      ApplyPointwise(torch::cat(weights), torch::cat(biases), x01).chunk(3, 1);
  const auto query = qkv[0].split_with_sizes(split, 2);
  const auto key = qkv[1].split_with_sizes(split, 2);
  const auto value = qkv[2].split_with_sizes(split, 2);
  if (recorder.Enabled()) {
    const char* names[3] = {"query", "key", "value"};
    for (int i = 0; i < 3; ++i) {
      const auto parts = qkv[i].split_with_sizes(split, 2);
      recorder.Record(prefix + names[i] + "0", parts[0]);
      recorder.Record(prefix + names[i] + "1", parts[1]);
    }
  }

  const torch::Tensor q0 = SplitHeads(query[0], num_heads_);  // [B x D x H x N0]
  const torch::Tensor q1 = SplitHeads(query[1], num_heads_);  // [B x D x H x N1]
  const torch::Tensor k0 = SplitHeads(key[0], num_heads_);
  const torch::Tensor k1 = SplitHeads(key[1], num_heads_);
  const torch::Tensor v0 = SplitHeads(value[0], num_heads_);
  const torch::Tensor v1 = SplitHeads(value[1], num_heads_);

  const int64_t tile = AttentionTileRows();
  const torch::Tensor self0 = MultiHeadAttention(q0, k0, v0, scale_, tile);  // [B x D x H x N0]
  const torch::Tensor self1 = MultiHeadAttention(q1, k1, v1, scale_, tile);  // [B x D x H x N1]

  // One cross similarity for both directions.
  const auto [cross0, cross1] = BidirectionalAttention(q0, k1, v0, v1, scale_, tile);  // [B x D x H x N0/N1]

  // The single `merge` projects all four messages in one call.
  const torch::Tensor messages = ApplyPointwise(merge_,
      torch::cat({self0.reshape({batch, channels, n0}), self1.reshape({batch, channels, n1}),
                  cross0.reshape({batch, channels, n0}), cross1.reshape({batch, channels, n1})},
                 2));
  const auto merged = messages.split_with_sizes({n0, n1, n0, n1}, 2);
  recorder.Record(prefix + "self_msg0", merged[0]);
  recorder.Record(prefix + "self_msg1", merged[1]);
  recorder.Record(prefix + "cross_msg0", merged[2]);
  recorder.Record(prefix + "cross_msg1", merged[3]);

  // Shared MLP over [state, self, cross] for both images: [B x 3C x (N0+N1)].
  const torch::Tensor fused =
      torch::cat({x01, torch::cat({merged[0], merged[1]}, 2),
                  torch::cat({merged[2], merged[3]}, 2)},
                 1);
  const auto delta = ApplySequential(mlp_, fused).split_with_sizes(split, 2);
  recorder.Record(prefix + "mlp_delta0", delta[0]);
  recorder.Record(prefix + "mlp_delta1", delta[1]);
  return {x0 + delta[0].to(x0.scalar_type()), x1 + delta[1].to(x1.scalar_type())};
}

}  // namespace sceneglue
