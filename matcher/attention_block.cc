#include "matcher/attention_block.h"

namespace sceneglue {

torch::Tensor MultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key,
                                 const torch::Tensor& value, double scale) {
  const torch::Tensor similarity = torch::einsum("bdhn,bdhm->bhnm", {query, key}) * scale;  // [B x H x N x M]
  return torch::einsum("bhnm,bdhm->bdhn", {torch::softmax(similarity, -1), value});
}

}  // namespace sceneglue
