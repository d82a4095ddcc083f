#include "matcher/attention_block.h"

namespace sceneglue {

torch::nn::ModuleList QueryKeyValueProjections(int64_t channels) {
  return torch::nn::ModuleList(PointwiseConv(channels, channels), PointwiseConv(channels, channels),
                               PointwiseConv(channels, channels));
}

torch::nn::Sequential ResidualMlp(int64_t parts, int64_t channels, int64_t hidden) {
  return torch::nn::Sequential(PointwiseConv(parts * channels, hidden), TransLN(hidden), torch::nn::GELU(),
                               PointwiseConv(hidden, channels));
}

torch::Tensor MultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key,
                                 const torch::Tensor& value, double scale) {
  const torch::Tensor similarity = torch::einsum("bdhn,bdhm->bhnm", {query, key}) * scale;  // [B x H x N x M]
  return torch::einsum("bhnm,bdhm->bdhn", {torch::softmax(similarity, -1), value});
}

}  // namespace sceneglue
