#include "matcher/fused_attention.h"

#include <algorithm>

#include "matcher/attention_softmax.h"
#include "util/error.h"

namespace sceneglue {
namespace {

void ExpShiftTileInPlace(torch::Tensor& tile, float scale, torch::Tensor& inverse_sums) {
  const int64_t cols = tile.size(-1);
  const int64_t rows = tile.numel() / cols;
  const int threads = std::max(1, at::get_num_threads());
  float* sums = inverse_sums.data_ptr<float>();
  if (tile.scalar_type() == torch::kBFloat16) {
    ExpShiftRowsInPlace(reinterpret_cast<uint16_t*>(tile.data_ptr<at::BFloat16>()), rows, cols, scale, sums,
                        threads);
  } else {
    ExpShiftRowsInPlace(tile.data_ptr<float>(), rows, cols, scale, sums, threads);
  }
}

}  // namespace

bool FusedAttentionApplies(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value) {
  const auto type = query.scalar_type();
  const bool supported_type = type == torch::kFloat32 || type == torch::kBFloat16;
  return supported_type && key.scalar_type() == type && value.scalar_type() == type && query.device().is_cpu() &&
         !(torch::GradMode::is_enabled() && (query.requires_grad() || key.requires_grad() || value.requires_grad()));
}

torch::Tensor FusedMultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key,
                                      const torch::Tensor& value, double scale, int64_t tile_rows) {
  SG_CHECK(query.dim() == 4 && key.dim() == 4 && value.dim() == 4, "fused attention: expected [B x D x H x N] inputs");
  SG_CHECK(FusedAttentionApplies(query, key, value),
           "fused attention: needs CPU float32/bfloat16 inputs of one type and no autograd");
  const int64_t batch = query.size(0), dim = query.size(1), heads = query.size(2), n = query.size(3);
  const int64_t m = key.size(3), value_dim = value.size(1);
  SG_CHECK(key.size(0) == batch && key.size(1) == dim && key.size(2) == heads && value.size(0) == batch &&
               value.size(2) == heads && value.size(3) == m,
           "fused attention: query ", query.sizes(), " key ", key.sizes(), " value ", value.sizes(), " disagree");
  SG_CHECK(tile_rows >= 1 && scale > 0, "fused attention: tile_rows ", tile_rows, " scale ", scale);
  const int64_t groups = batch * heads;
  if (n == 0 || m == 0) return torch::zeros({batch, value_dim, heads, n}, value.options());

  // Head-major copies, once per call (small next to the tiles).
  const torch::Tensor q = query.permute({0, 2, 3, 1}).reshape({groups, n, dim}).contiguous();         // [BH x N x D]
  const torch::Tensor kt = key.permute({0, 2, 1, 3}).reshape({groups, dim, m}).contiguous();          // [BH x D x M]
  const torch::Tensor v = value.permute({0, 2, 3, 1}).reshape({groups, m, value_dim}).contiguous();   // [BH x M x Dv]
  torch::Tensor out = torch::empty({groups, n, value_dim}, value.options());                          // [BH x N x Dv]

  const int64_t tile = std::min(tile_rows, n);
  torch::Tensor similarity = torch::empty({groups, tile, m}, query.options());              // [BH x T x M]
  torch::Tensor weighted = torch::empty({groups, tile, value_dim}, value.options());        // [BH x T x Dv]
  torch::Tensor inverse_sums = torch::empty({groups, tile, 1}, query.options().dtype(torch::kFloat32));
  for (int64_t begin = 0; begin < n; begin += tile) {
    const int64_t rows = std::min(tile, n - begin);
    if (rows != tile) {  // the last, shorter tile
      similarity = torch::empty({groups, rows, m}, query.options());
      weighted = torch::empty({groups, rows, value_dim}, value.options());
      inverse_sums = torch::empty({groups, rows, 1}, inverse_sums.options());
    }
    at::bmm_out(similarity, q.narrow(1, begin, rows), kt);
    ExpShiftTileInPlace(similarity, static_cast<float>(scale), inverse_sums);
    at::bmm_out(weighted, similarity, v);
    torch::Tensor out_rows = out.narrow(1, begin, rows);
    at::mul_out(out_rows, weighted, inverse_sums);
  }
  return out.view({batch, heads, n, value_dim}).permute({0, 3, 1, 2});  // [B x Dv x H x N]
}

}  // namespace sceneglue
