#include "matcher/parallel_attention_block.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "matcher/attention_layout.h"
#include "matcher/fused_attention.h"

namespace sceneglue {

ParallelAttentionBlockImpl::ParallelAttentionBlockImpl(int64_t channels, int64_t num_heads, int64_t mlp_ratio)
    : num_heads_(num_heads), scale_(1.0 / std::sqrt(static_cast<double>(channels))) {
  merge_ = register_module("merge", PointwiseConv(channels, channels));
  proj_ = register_module("proj", QueryKeyValueProjections(channels));
  mlp_ = register_module("mlp", ResidualMlp(3, channels, mlp_ratio * channels));
}

std::pair<torch::Tensor, torch::Tensor> ParallelAttentionBlockImpl::forward(const torch::Tensor& x0,
                                                                            const torch::Tensor& x1,
                                                                            const Recorder& recorder,
                                                                            const std::string& prefix) {
  return UsesBuffers(x0, x1, recorder) ? ForwardIntoBuffers(x0, x1) : ForwardWithOps(x0, x1, recorder, prefix);
}

bool ParallelAttentionBlockImpl::UsesBuffers(const torch::Tensor& x0, const torch::Tensor& x1,
                                             const Recorder& recorder) const {
  const torch::Tensor& weight = merge_->weight;
  return AttentionTileRows() > 0 && !recorder.Enabled() && x0.size(0) == 1 && x1.size(0) == 1 && x0.size(2) > 0 &&
         x1.size(2) > 0 && FusedAttentionApplies(weight, weight, weight) && x0.device().is_cpu();
}

std::pair<torch::Tensor, torch::Tensor> ParallelAttentionBlockImpl::ForwardWithOps(const torch::Tensor& x0,
                                                                                   const torch::Tensor& x1,
                                                                                   const Recorder& recorder,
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
  const std::vector<torch::Tensor> qkv = ApplyPointwise(torch::cat(weights), torch::cat(biases), x01).chunk(3, 1);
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
  const torch::Tensor messages =
      ApplyPointwise(merge_, torch::cat({self0.reshape({batch, channels, n0}), self1.reshape({batch, channels, n1}),
                                         cross0.reshape({batch, channels, n0}), cross1.reshape({batch, channels, n1})},
                                        2));
  const auto merged = messages.split_with_sizes({n0, n1, n0, n1}, 2);
  recorder.Record(prefix + "self_msg0", merged[0]);
  recorder.Record(prefix + "self_msg1", merged[1]);
  recorder.Record(prefix + "cross_msg0", merged[2]);
  recorder.Record(prefix + "cross_msg1", merged[3]);

  // Shared MLP over [state, self, cross] for both images: [B x 3C x (N0+N1)].
  const torch::Tensor fused =
      torch::cat({x01, torch::cat({merged[0], merged[1]}, 2), torch::cat({merged[2], merged[3]}, 2)}, 1);
  const auto delta = ApplySequential(mlp_, fused).split_with_sizes(split, 2);
  recorder.Record(prefix + "mlp_delta0", delta[0]);
  recorder.Record(prefix + "mlp_delta1", delta[1]);
  return {x0 + delta[0].to(x0.scalar_type()), x1 + delta[1].to(x1.scalar_type())};
}

namespace {

// The official head split puts channel c = d * H + h (SplitHeads); the
// buffers below keep each head's channels together, c' = h * D + d.
// Returns, for each c', its official c.
torch::Tensor HeadMajorChannelOrder(int64_t channels, int64_t heads) {
  return torch::arange(channels, torch::kLong).view({channels / heads, heads}).t().reshape({channels});
}

}  // namespace

// The MLP's first map W1 = [Wa | Wb | Wc] ([2C x 3C]) takes [state; merge(self);
// merge(cross)] with merge(m) = Wm m + bm, so it equals one map of
// [state; self; cross]: [Wa | Wb Wm | Wc Wm] and bias b1 + (Wb + Wc) bm, with
// Wm's columns in the buffers' head-major channel order. One GEMM instead of
// three (the merge's two ran at ~410 GFLOP/s, their operand transposed);
// computed in float32, stored in the weights' type, kept until a parameter
// changes.
ParallelAttentionBlockImpl::MergedMap ParallelAttentionBlockImpl::MergedHiddenMap(const torch::Tensor& order) {
  std::lock_guard<std::mutex> lock(*merged_map_mutex_);
  const auto hidden_map = mlp_->ptr<torch::nn::Conv1dImpl>(0);
  const std::vector<int64_t> version =
      ParameterVersion({merge_->weight, merge_->bias, hidden_map->weight, hidden_map->bias});
  if (merged_map_.version == version) return merged_map_;
  torch::NoGradGuard no_grad;
  const int64_t channels = merge_->weight.size(0);
  const torch::Tensor w1 = hidden_map->weight.squeeze(2).to(torch::kFloat32);                     // [2C x 3C]
  const torch::Tensor wm = merge_->weight.squeeze(2).to(torch::kFloat32).index_select(1, order);  // [C x C']
  const torch::Tensor bm = merge_->bias.to(torch::kFloat32);                                      // [C]
  const torch::Tensor wb = w1.narrow(1, channels, channels), wc = w1.narrow(1, 2 * channels, channels);
  merged_map_.weight = torch::cat({w1.narrow(1, 0, channels), at::mm(wb, wm), at::mm(wc, wm)}, 1)
                           .to(hidden_map->weight.scalar_type())
                           .contiguous();
  merged_map_.bias = (hidden_map->bias.to(torch::kFloat32) + at::mv(wb + wc, bm)).to(hidden_map->bias.scalar_type());
  merged_map_.version = version;
  return merged_map_;
}

ParallelAttentionBlockImpl::MergedMap ParallelAttentionBlockImpl::QueryKeyValueMap(const torch::Tensor& order) {
  std::lock_guard<std::mutex> lock(*merged_map_mutex_);
  std::vector<torch::Tensor> parameters;
  for (size_t i = 0; i < 3; ++i) {
    const auto conv = proj_->ptr<torch::nn::Conv1dImpl>(i);
    parameters.push_back(conv->weight);
    parameters.push_back(conv->bias);
  }
  const std::vector<int64_t> version = ParameterVersion(parameters);
  if (qkv_map_.version == version) return qkv_map_;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> weights, biases;
  for (size_t i = 0; i < 3; ++i) {
    weights.push_back(parameters[2 * i].squeeze(2).index_select(0, order));
    biases.push_back(parameters[2 * i + 1].index_select(0, order));
  }
  qkv_map_.weight = torch::cat(weights);            // [3C x C]
  qkv_map_.bias = torch::cat(biases).unsqueeze(1);  // [3C x 1]
  qkv_map_.version = version;
  return qkv_map_;
}

// Buffers, so that each map writes where the next one reads and nothing is
// copied between them:
// - q/k/v of both images by one GEMM whose output rows are in head-major
//   channel order: each image's keys are the attention's [H x D x N] operand
//   after a copy of their rows, queries and values one transpose each, and
//   the cross attention reuses the self attention's.
// - the four messages written by the attention kernels straight into one
//   token-major buffer [(2 N0 + 2 N1) x C] (channels head-major), then
//   transposed into rows C..3C of the MLP's input [3C x (N0 + N1)] =
//   [state; self messages; cross messages], whose rows 0..C hold the state
//   in the weights' type (the q/k/v GEMM's input too); the merge map is
//   folded into the MLP's first map (MergedHiddenMap).
std::pair<torch::Tensor, torch::Tensor> ParallelAttentionBlockImpl::ForwardIntoBuffers(const torch::Tensor& x0,
                                                                                       const torch::Tensor& x1) {
  const int64_t channels = x0.size(1), heads = num_heads_, head_dim = channels / heads;
  const int64_t n0 = x0.size(2), n1 = x1.size(2), n01 = n0 + n1;
  const auto options = merge_->weight.options();
  const torch::Tensor order = HeadMajorChannelOrder(channels, heads);

  torch::Tensor mlp_input = torch::empty({3 * channels, n01}, options);  // [3C x (N0+N1)]
  const torch::Tensor state = mlp_input.narrow(0, 0, channels);
  const int threads = std::max(1, torch::get_num_threads());
  auto write_state = [&](const torch::Tensor& x, int64_t begin, int64_t n) {
    torch::Tensor rows = state.narrow(1, begin, n);  // [C x n], row stride N0 + N1
    if (x.scalar_type() == torch::kFloat32 && options.dtype() == torch::kBFloat16 && x.is_contiguous()) {
      // The float32 residual stream into bfloat16 rows (libtorch's strided cast ran on one thread).
      ConvertRowsToBfloat16(x.data_ptr<float>(), n, reinterpret_cast<uint16_t*>(rows.data_ptr<at::BFloat16>()), n01,
                            channels, n, threads);
    } else {
      rows.copy_(x[0]);
    }
  };
  write_state(x0, 0, n0);
  write_state(x1, n0, n1);

  const MergedMap qkv_map = QueryKeyValueMap(order);  // [3C x C], [3C x 1]
  struct HeadMajorInputs {
    torch::Tensor queries, keys_t, values;  // [H x N x D], [H x D x N], [H x N x D]
  };
  // One GEMM for both images: its operand is the state's whole rows (a
  // column block of them has a row stride oneDNN's fast kernel refuses).
  const torch::Tensor qkv = torch::addmm(qkv_map.bias, qkv_map.weight, state);  // [3C x (N0+N1)]
  auto project = [&](int64_t begin, int64_t n) {
    auto part = [&](int64_t index) { return qkv.narrow(0, index * channels, channels).narrow(1, begin, n); };
    return HeadMajorInputs{HeadMajorRowsOfChannels(part(0), heads), part(1).contiguous().view({heads, head_dim, n}),
                           HeadMajorRowsOfChannels(part(2), heads)};
  };
  const HeadMajorInputs image0 = project(0, n0), image1 = project(n0, n1);

  // [self0 | self1 | cross0 | cross1] tokens x C (head-major channels).
  torch::Tensor messages = torch::empty({2 * n01, channels}, options);
  auto heads_of = [&](int64_t begin, int64_t n) {  // [H x N x D] view, strides (D, C, 1)
    return messages.narrow(0, begin, n).view({n, heads, head_dim}).transpose(0, 1);
  };
  const int64_t tile = AttentionTileRows();
  FusedAttentionHeadMajorInto(image0.queries, image0.keys_t, image0.values, scale_, tile, heads_of(0, n0));
  FusedAttentionHeadMajorInto(image1.queries, image1.keys_t, image1.values, scale_, tile, heads_of(n0, n1));
  FusedBidirectionalAttentionHeadMajorInto(image0.queries, image1.keys_t, image0.values, image1.values, scale_, tile,
                                           heads_of(n01, n0), heads_of(n01 + n0, n1));

  // The messages' channels as rows C..3C of the MLP input, unmerged (the
  // merge map is folded into the MLP's first map, MergedHiddenMap): each
  // head's [N01 x D] columns of the token-major buffer become its D rows.
  for (int64_t part = 0; part < 2; ++part) {
    const torch::Tensor rows = mlp_input.narrow(0, (1 + part) * channels, channels);  // [C' x N01], contiguous
    const torch::Tensor tokens = messages.narrow(0, part * n01, n01);                 // [N01 x C']
    if (options.dtype() == torch::kFloat32) {
      TransposeHeads(tokens.data_ptr<float>(), head_dim, channels, rows.data_ptr<float>(), heads, n01, head_dim,
                     threads);
    } else {
      TransposeHeads(reinterpret_cast<const uint16_t*>(tokens.data_ptr<at::BFloat16>()), head_dim, channels,
                     reinterpret_cast<uint16_t*>(rows.data_ptr<at::BFloat16>()), heads, n01, head_dim, threads);
    }
  }

  // The MLP (conv, LayerNorm, GELU, conv) with the merge in its first conv,
  // that conv's bias and the GELU folded into the LayerNorm's passes and the
  // last conv's bias into the residual sum.
  const auto output_map = mlp_->ptr<torch::nn::Conv1dImpl>(3);
  const MergedMap hidden_map = MergedHiddenMap(order);
  const torch::Tensor hidden = mlp_->ptr<TransLNImpl>(1)->ForwardFused(
      at::mm(hidden_map.weight, mlp_input).unsqueeze(0), hidden_map.bias, /*gelu=*/true);  // [1 x 2C x N01]
  const torch::Tensor delta = at::mm(output_map->weight.squeeze(2), hidden[0]);            // [C x (N0+N1)]
  auto residual = [&](const torch::Tensor& x, int64_t begin, int64_t n) {
    const torch::Tensor part = delta.narrow(1, begin, n);
    if (x.scalar_type() != torch::kFloat32) {  // a bfloat16 residual stream
      return x + (part + output_map->bias.unsqueeze(1)).to(x.scalar_type()).unsqueeze(0);
    }
    const torch::Tensor input = x.contiguous(), bias = output_map->bias.to(torch::kFloat32).contiguous();
    torch::Tensor out = torch::empty_like(input);  // [1 x C x N]
    if (part.scalar_type() == torch::kBFloat16) {
      AddResidual(input.data_ptr<float>(), reinterpret_cast<const uint16_t*>(part.data_ptr<at::BFloat16>()),
                  part.stride(0), bias.data_ptr<float>(), out.data_ptr<float>(), channels, n, threads);
    } else {
      AddResidual(input.data_ptr<float>(), part.data_ptr<float>(), part.stride(0), bias.data_ptr<float>(),
                  out.data_ptr<float>(), channels, n, threads);
    }
    return out;
  };
  return {residual(x0, 0, n0), residual(x1, n0, n1)};
}

}  // namespace sceneglue
