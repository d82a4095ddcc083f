#include "matcher/attention_block.h"

#include <algorithm>

#include "matcher/fused_attention.h"

namespace sceneglue {

torch::nn::ModuleList QueryKeyValueProjections(int64_t channels) {
  return torch::nn::ModuleList(PointwiseConv(channels, channels), PointwiseConv(channels, channels),
                               PointwiseConv(channels, channels));
}

torch::nn::Sequential ResidualMlp(int64_t parts, int64_t channels, int64_t hidden) {
  return torch::nn::Sequential(PointwiseConv(parts * channels, hidden), TransLN(hidden), torch::nn::GELU(),
                               PointwiseConv(hidden, channels));
}

torch::Tensor MultiHeadAttentionLibtorch(const torch::Tensor& query, const torch::Tensor& key,
                                         const torch::Tensor& value, double scale, int64_t tile_rows) {
  auto attend = [&](const torch::Tensor& q) {
    const torch::Tensor similarity = torch::einsum("bdhn,bdhm->bhnm", {q, key}) * scale;  // [B x H x T x M]
    return torch::einsum("bhnm,bdhm->bdhn", {torch::softmax(similarity, -1), value});     // [B x D x H x T]
  };
  const int64_t n = query.size(3);
  if (tile_rows <= 0 || tile_rows >= n) return attend(query);
  torch::Tensor out = torch::empty({query.size(0), value.size(1), query.size(2), n}, value.options());
  for (int64_t begin = 0; begin < n; begin += tile_rows) {
    const int64_t end = std::min(n, begin + tile_rows);
    out.slice(3, begin, end).copy_(attend(query.slice(3, begin, end)));
  }
  return out;
}

torch::Tensor MultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value,
                                 double scale, int64_t tile_rows) {
  if (tile_rows > 0 && FusedAttentionApplies(query, key, value)) {
    return FusedMultiHeadAttention(query, key, value, scale, tile_rows);
  }
  return MultiHeadAttentionLibtorch(query, key, value, scale, tile_rows);
}

std::pair<torch::Tensor, torch::Tensor> BidirectionalAttention(const torch::Tensor& query0, const torch::Tensor& key1,
                                                               const torch::Tensor& value0, const torch::Tensor& value1,
                                                               double scale, int64_t tile_rows) {
  if (tile_rows > 0 && FusedAttentionApplies(query0, key1, value1) && FusedAttentionApplies(value0, value0, value0) &&
      value0.scalar_type() == query0.scalar_type()) {
    return FusedBidirectionalAttention(query0, key1, value0, value1, scale, tile_rows);
  }
  if (tile_rows > 0) {
    // Image 1's column softmax of q0·k1ᵀ is the row softmax of k1·q0ᵀ: two
    // tiled attentions instead of the whole similarity.
    return {MultiHeadAttentionLibtorch(query0, key1, value1, scale, tile_rows),
            MultiHeadAttentionLibtorch(key1, query0, value0, scale, tile_rows)};
  }
  const torch::Tensor similarity = torch::einsum("bdhn,bdhm->bhnm", {query0, key1}) * scale;  // [B x H x N0 x N1]
  return {torch::einsum("bhnm,bdhm->bdhn", {torch::softmax(similarity, 3), value1}),
          torch::einsum("bhnm,bdhn->bdhm", {torch::softmax(similarity, 2), value0})};
}

}  // namespace sceneglue
