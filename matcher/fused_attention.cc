#include "matcher/fused_attention.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "matcher/attention_layout.h"
#include "matcher/attention_softmax.h"
#include "matcher/bf16_dot_kernels.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// exp(-30): below it a column sum may hide underflowed terms (see FusedBidirectionalAttention).
const float kMinColumnSum = std::exp(-30.0f);

void ExpShiftTileInPlace(torch::Tensor& tile, float scale, torch::Tensor& inverse_sums, float* shifts = nullptr) {
  const int64_t cols = tile.size(-1);
  const int64_t rows = tile.numel() / cols;
  const int threads = std::max(1, at::get_num_threads());
  float* sums = inverse_sums.data_ptr<float>();
  if (tile.scalar_type() == torch::kBFloat16) {
    ExpShiftRowsInPlace(reinterpret_cast<uint16_t*>(tile.data_ptr<at::BFloat16>()), rows, cols, scale, sums, threads,
                        shifts);
  } else {
    ExpShiftRowsInPlace(tile.data_ptr<float>(), rows, cols, scale, sums, threads, shifts);
  }
}

// out [G x T x C] <- in [G x T x C] * scales [G x T x 1] (float32), in the
// storage type of `in` and `out`: one pass, no promoted temporary.
void ScaleRowsInto(const torch::Tensor& in, const torch::Tensor& scales, torch::Tensor out) {
  SG_CHECK(in.dim() == 3 && out.sizes() == in.sizes() && in.stride(2) == 1 && out.stride(2) == 1 &&
               in.scalar_type() == out.scalar_type() && scales.scalar_type() == torch::kFloat32 &&
               scales.is_contiguous() && scales.numel() == in.size(0) * in.size(1),
           "scale rows: in ", in.sizes(), " out ", out.sizes(), " scales ", scales.sizes());
  const StridedRows in_layout{in.stride(1), in.stride(0)}, out_layout{out.stride(1), out.stride(0)};
  if (in.scalar_type() == torch::kBFloat16) {
    ScaleRows(reinterpret_cast<const uint16_t*>(in.data_ptr<at::BFloat16>()), in_layout,
              reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>()), out_layout, in.size(0), in.size(1), in.size(2),
              scales.data_ptr<float>());
  } else {
    ScaleRows(in.data_ptr<float>(), in_layout, out.data_ptr<float>(), out_layout, in.size(0), in.size(1), in.size(2),
              scales.data_ptr<float>());
  }
}

uint16_t* Bfloat16Data(const torch::Tensor& t) { return reinterpret_cast<uint16_t*>(t.data_ptr<at::BFloat16>()); }

// Keys kt [G x D x M] packed once per attention for SimilarityRowsBfloat16
// (bfloat16, AVX512-BF16 without AMX: Bfloat16DotKernelsApply), with the
// row maxima the kernel finds; empty where the kernels do not apply.
struct PackedKeys {
  torch::Tensor pairs;    // [G x D/2 x PaddedKeyCount(M)] 32-bit pairs
  torch::Tensor row_max;  // [G x T] float32, per tile
  bool Empty() const { return !pairs.defined(); }
};

bool DotKernelsApply(const torch::Tensor& q, const torch::Tensor& kt) {
  return q.scalar_type() == torch::kBFloat16 && Bfloat16DotKernelsApply() && q.size(2) % 2 == 0 && q.stride(2) == 1 &&
         kt.stride(2) == 1 && kt.size(2) >= 1;
}

PackedKeys PackKeys(const torch::Tensor& q, const torch::Tensor& kt, int64_t tile_rows) {
  if (!DotKernelsApply(q, kt)) return {};
  const int64_t groups = kt.size(0), dim = kt.size(1), keys = kt.size(2), padded = PaddedKeyCount(keys);
  PackedKeys packed{torch::empty({groups, dim / 2, padded}, kt.options().dtype(torch::kInt32)),
                    torch::empty({groups, std::min(tile_rows, q.size(1))}, kt.options().dtype(torch::kFloat32))};
  PackKeyPairs(Bfloat16Data(kt), {kt.stride(1), kt.stride(0)}, groups, dim, keys,
               reinterpret_cast<uint32_t*>(packed.pairs.data_ptr<int32_t>()), std::max(1, at::get_num_threads()));
  return packed;
}

// similarity [G x T x M] (unit last stride) <- q_rows [G x T x D] · keys, and packed.row_max.
void SimilarityTile(const torch::Tensor& q_rows, const PackedKeys& packed, torch::Tensor& similarity) {
  SimilarityRowsBfloat16(Bfloat16Data(q_rows), {q_rows.stride(1), q_rows.stride(0)},
                         reinterpret_cast<const uint32_t*>(packed.pairs.data_ptr<int32_t>()), q_rows.size(0),
                         q_rows.size(1), q_rows.size(2), similarity.size(2), Bfloat16Data(similarity),
                         {similarity.stride(1), similarity.stride(0)}, packed.row_max.data_ptr<float>(),
                         std::max(1, at::get_num_threads()));
}

// A similarity tile [G x T x M]. For the bidirectional attention's column
// kernel its rows are padded to an odd number of cache lines: rows ~4 KB
// apart fall into the same L1 sets, and the kernel, which walks a column
// block down all T rows, ran 20% slower (oneDNN's value GEMM loses ~0.1 ms
// per tile on the padded rows, less than the kernel gains: forward 2,048
// keypoints 405 -> 401 ms).
torch::Tensor SimilarityBuffer(int64_t groups, int64_t rows, int64_t keys, const torch::TensorOptions& options,
                               bool padded) {
  if (!padded) return torch::empty({groups, rows, keys}, options);
  constexpr int64_t kLineElements = 32;  // bfloat16 per 64-byte line
  int64_t lines = (keys + kLineElements - 1) / kLineElements;
  if (lines % 2 == 0) ++lines;
  return torch::empty({groups, rows, lines * kLineElements}, options).narrow(2, 0, keys);
}

// acc1 [G x (Dv+1) x N1] (float32) += [v0 * w | w]ᵀ P for one tile: v0
// [G x T x Dv], row weights w [G x T x 1], P = similarity [G x T x N1]; the
// operand pairs in row_pairs [G x ceil(T/2) x (Dv+1)] (32-bit). Heads and
// column blocks over the threads.
void AccumulateColumnsWithKernel(const torch::Tensor& v0, const torch::Tensor& row_weights,
                                 const torch::Tensor& similarity, torch::Tensor& row_pairs, torch::Tensor& acc1) {
  const int64_t groups = v0.size(0), rows = v0.size(1), value_dim = v0.size(2);
  const int threads = std::max(1, at::get_num_threads());
  uint32_t* pairs = reinterpret_cast<uint32_t*>(row_pairs.data_ptr<int32_t>());
  PackScaledRowPairs(Bfloat16Data(v0), {v0.stride(1), v0.stride(0)}, groups, rows, value_dim,
                     row_weights.data_ptr<float>(), pairs, threads);
  AccumulateColumnProductsBfloat16(pairs, groups, value_dim + 1, rows, Bfloat16Data(similarity),
                                   {similarity.stride(1), similarity.stride(0)}, similarity.size(2),
                                   acc1.data_ptr<float>(), threads);
}

// One tile of query rows [G x T x D]: similarity [G x T x M] <- q_rows·kt,
// turned in place into exp(scale (s - max)) (shifts: the row shifts, if
// given), out_rows [G x T x Dv] <- (similarity·v) / row sums. With packed
// keys the similarity and its row maxima come from the AVX512-BF16 kernel.
void AttendTile(const torch::Tensor& q_rows, const torch::Tensor& kt, const PackedKeys& packed, const torch::Tensor& v,
                double scale, torch::Tensor& similarity, torch::Tensor& weighted, torch::Tensor& inverse_sums,
                torch::Tensor out_rows, float* shifts = nullptr) {
  if (packed.Empty()) {
    at::bmm_out(similarity, q_rows, kt);
    ExpShiftTileInPlace(similarity, static_cast<float>(scale), inverse_sums, shifts);
  } else {
    SimilarityTile(q_rows, packed, similarity);
    ExpShiftRowsInPlaceFromMaxima(Bfloat16Data(similarity), similarity.size(0) * similarity.size(1), similarity.size(2),
                                  similarity.stride(1), static_cast<float>(scale), packed.row_max.data_ptr<float>(),
                                  inverse_sums.data_ptr<float>(), std::max(1, at::get_num_threads()), shifts);
  }
  at::bmm_out(weighted, similarity, v);
  ScaleRowsInto(weighted, inverse_sums, out_rows);
}

// The tile loop of one attention over head-major tensors: q [G x N x D],
// kt [G x D x M], v [G x M x Dv] -> out [G x N x Dv] (any strides, the last 1).
void AttendHeadMajorInto(const torch::Tensor& q, const torch::Tensor& kt, const torch::Tensor& v, double scale,
                         int64_t tile_rows, torch::Tensor out) {
  const int64_t groups = q.size(0), n = q.size(1), m = kt.size(2), value_dim = v.size(2);
  const int64_t tile = std::min(tile_rows, n);
  torch::Tensor similarity = torch::empty({groups, tile, m}, q.options());        // [G x T x M]
  torch::Tensor weighted = torch::empty({groups, tile, value_dim}, v.options());  // [G x T x Dv]
  torch::Tensor inverse_sums = torch::empty({groups, tile, 1}, q.options().dtype(torch::kFloat32));
  PackedKeys packed = PackKeys(q, kt, tile);
  for (int64_t begin = 0; begin < n; begin += tile) {
    const int64_t rows = std::min(tile, n - begin);
    if (rows != tile) {  // the last, shorter tile
      similarity = torch::empty({groups, rows, m}, q.options());
      weighted = torch::empty({groups, rows, value_dim}, v.options());
      inverse_sums = torch::empty({groups, rows, 1}, inverse_sums.options());
      if (!packed.Empty()) packed.row_max = torch::empty({groups, rows}, inverse_sums.options());
    }
    AttendTile(q.narrow(1, begin, rows), kt, packed, v, scale, similarity, weighted, inverse_sums,
               out.narrow(1, begin, rows));
  }
}

torch::Tensor AttendHeadMajor(const torch::Tensor& q, const torch::Tensor& kt, const torch::Tensor& v, double scale,
                              int64_t tile_rows) {
  torch::Tensor out = torch::empty({q.size(0), q.size(1), v.size(2)}, v.options());  // [G x N x Dv]
  AttendHeadMajorInto(q, kt, v, scale, tile_rows, out);
  return out;
}

// [B x D x H x N] -> head-major [BH x N x D] (rows) or [BH x D x N] (columns).
torch::Tensor HeadMajorRows(const torch::Tensor& x) {
  return x.permute({0, 2, 3, 1}).reshape({x.size(0) * x.size(2), x.size(3), x.size(1)}).contiguous();
}
torch::Tensor HeadMajorColumns(const torch::Tensor& x) {
  return x.permute({0, 2, 1, 3}).reshape({x.size(0) * x.size(2), x.size(1), x.size(3)}).contiguous();
}
// Head-major [BH x N x Dv] -> [B x Dv x H x N].
torch::Tensor FromHeadMajorRows(const torch::Tensor& x, int64_t batch, int64_t heads) {
  return x.view({batch, heads, x.size(1), x.size(2)}).permute({0, 3, 1, 2});
}

void CheckAttentionShapes(const char* what, const torch::Tensor& query, const torch::Tensor& key,
                          const torch::Tensor& value) {
  SG_CHECK(query.dim() == 4 && key.dim() == 4 && value.dim() == 4, what, ": expected [B x D x H x N] inputs");
  SG_CHECK(FusedAttentionApplies(query, key, value), what,
           ": needs CPU float32/bfloat16 inputs of one type and no autograd");
  SG_CHECK(key.size(0) == query.size(0) && key.size(1) == query.size(1) && key.size(2) == query.size(2) &&
               value.size(0) == query.size(0) && value.size(2) == query.size(2) && value.size(3) == key.size(3),
           what, ": query ", query.sizes(), " key ", key.sizes(), " value ", value.sizes(), " disagree");
}

// q [G x N x D], kt [G x D x M], v [G x M x Dv] (the GEMMs take any strides;
// contiguous is their fast case), out [G x N x Dv] with unit last stride (the
// row kernels need it); one CPU type, no autograd.
void CheckHeadMajorShapes(const char* what, const torch::Tensor& q, const torch::Tensor& kt, const torch::Tensor& v,
                          const torch::Tensor& out) {
  SG_CHECK(q.dim() == 3 && kt.dim() == 3 && v.dim() == 3 && out.dim() == 3, what,
           ": expected head-major [G x N x D] tensors");
  SG_CHECK(FusedAttentionApplies(q, kt, v) && out.scalar_type() == q.scalar_type(), what,
           ": needs CPU float32/bfloat16 inputs of one type and no autograd");
  SG_CHECK(kt.size(0) == q.size(0) && kt.size(1) == q.size(2) && v.size(0) == q.size(0) && v.size(1) == kt.size(2) &&
               out.size(0) == q.size(0) && out.size(1) == q.size(1) && out.size(2) == v.size(2),
           what, ": q ", q.sizes(), " kt ", kt.sizes(), " v ", v.sizes(), " out ", out.sizes(), " disagree");
  SG_CHECK(out.stride(2) == 1, what, ": the output's rows must be contiguous");
}

// acc (float32) += part (bfloat16), both [G x R x C] contiguous.
void AccumulateInto(torch::Tensor& acc, const torch::Tensor& part) {
  SG_CHECK(acc.is_contiguous() && part.is_contiguous() && acc.numel() == part.numel() &&
               acc.scalar_type() == torch::kFloat32 && part.scalar_type() == torch::kBFloat16,
           "accumulate: acc ", acc.sizes(), " part ", part.sizes());
  AccumulateBfloat16(reinterpret_cast<const uint16_t*>(part.data_ptr<at::BFloat16>()), acc.data_ptr<float>(),
                     acc.numel());
}

}  // namespace

bool FusedAttentionApplies(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value) {
  const auto type = query.scalar_type();
  const bool supported_type = type == torch::kFloat32 || type == torch::kBFloat16;
  return supported_type && key.scalar_type() == type && value.scalar_type() == type && query.device().is_cpu() &&
         !(torch::GradMode::is_enabled() && (query.requires_grad() || key.requires_grad() || value.requires_grad()));
}

torch::Tensor FusedMultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value,
                                      double scale, int64_t tile_rows) {
  CheckAttentionShapes("fused attention", query, key, value);
  SG_CHECK(tile_rows >= 1 && scale > 0, "fused attention: tile_rows ", tile_rows, " scale ", scale);
  const int64_t batch = query.size(0), heads = query.size(2), n = query.size(3), m = key.size(3);
  if (n == 0 || m == 0) return torch::zeros({batch, value.size(1), heads, n}, value.options());
  // Head-major copies, once per call (small next to the tiles).
  const torch::Tensor out =
      AttendHeadMajor(HeadMajorRows(query), HeadMajorColumns(key), HeadMajorRows(value), scale, tile_rows);
  return FromHeadMajorRows(out, batch, heads);  // [B x Dv x H x N]
}

std::pair<torch::Tensor, torch::Tensor> FusedBidirectionalAttention(const torch::Tensor& query0,
                                                                    const torch::Tensor& key1,
                                                                    const torch::Tensor& value0,
                                                                    const torch::Tensor& value1, double scale,
                                                                    int64_t tile_rows) {
  CheckAttentionShapes("bidirectional attention", query0, key1, value1);
  SG_CHECK(FusedAttentionApplies(value0, value0, value0) && value0.scalar_type() == query0.scalar_type() &&
               value0.dim() == 4 && value0.size(0) == query0.size(0) && value0.size(1) == value1.size(1) &&
               value0.size(2) == query0.size(2) && value0.size(3) == query0.size(3),
           "bidirectional attention: value0 ", value0.sizes(), " disagrees with query0 ", query0.sizes(), " value1 ",
           value1.sizes());
  SG_CHECK(tile_rows >= 1 && scale > 0, "bidirectional attention: tile_rows ", tile_rows, " scale ", scale);
  const int64_t batch = query0.size(0), heads = query0.size(2), n0 = query0.size(3), n1 = key1.size(3);
  const int64_t value_dim = value1.size(1), groups = batch * heads;
  if (n0 == 0 || n1 == 0) {
    return {torch::zeros({batch, value_dim, heads, n0}, value1.options()),
            torch::zeros({batch, value_dim, heads, n1}, value0.options())};
  }
  torch::Tensor out0 = torch::empty({groups, n0, value_dim}, value1.options());  // [G x N0 x Dv]
  torch::Tensor out1 = torch::empty({groups, n1, value_dim}, value0.options());  // [G x N1 x Dv]
  FusedBidirectionalAttentionHeadMajorInto(HeadMajorRows(query0), HeadMajorColumns(key1), HeadMajorRows(value0),
                                           HeadMajorRows(value1), scale, tile_rows, out0, out1);
  return {FromHeadMajorRows(out0, batch, heads), FromHeadMajorRows(out1, batch, heads)};
}

torch::Tensor HeadMajorRowsOfChannels(const torch::Tensor& map, int64_t heads) {
  SG_CHECK(map.dim() == 2 && heads >= 1 && map.size(0) % heads == 0 && map.stride(1) == 1 && map.device().is_cpu() &&
               (map.scalar_type() == torch::kFloat32 || map.scalar_type() == torch::kBFloat16),
           "head-major rows: map ", map.sizes(), " (strides ", map.strides(), ") for ", heads, " heads");
  const int64_t dim = map.size(0) / heads, tokens = map.size(1), row_stride = map.stride(0);
  torch::Tensor out = torch::empty({heads, tokens, dim}, map.options());
  const int threads = std::max(1, at::get_num_threads());
  if (map.scalar_type() == torch::kBFloat16) {
    TransposeHeads(reinterpret_cast<const uint16_t*>(map.data_ptr<at::BFloat16>()), dim * row_stride, row_stride,
                   reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>()), heads, dim, tokens, threads);
  } else {
    TransposeHeads(map.data_ptr<float>(), dim * row_stride, row_stride, out.data_ptr<float>(), heads, dim, tokens,
                   threads);
  }
  return out;
}

void FusedAttentionHeadMajorInto(const torch::Tensor& q, const torch::Tensor& kt, const torch::Tensor& v, double scale,
                                 int64_t tile_rows, torch::Tensor out) {
  CheckHeadMajorShapes("fused attention", q, kt, v, out);
  SG_CHECK(tile_rows >= 1 && scale > 0, "fused attention: tile_rows ", tile_rows, " scale ", scale);
  if (q.size(1) == 0) return;
  if (kt.size(2) == 0) {
    out.zero_();
    return;
  }
  AttendHeadMajorInto(q, kt, v, scale, tile_rows, out);
}

void FusedBidirectionalAttentionHeadMajorInto(const torch::Tensor& q0, const torch::Tensor& k1t,
                                              const torch::Tensor& v0, const torch::Tensor& v1, double scale,
                                              int64_t tile_rows, torch::Tensor out0, torch::Tensor out1) {
  CheckHeadMajorShapes("bidirectional attention", q0, k1t, v1, out0);
  CheckHeadMajorShapes("bidirectional attention (image 1)", k1t.transpose(1, 2), q0.transpose(1, 2), v0, out1);
  SG_CHECK(tile_rows >= 1 && scale > 0, "bidirectional attention: tile_rows ", tile_rows, " scale ", scale);
  const int64_t groups = q0.size(0), n0 = q0.size(1), n1 = k1t.size(2), value_dim = v1.size(2);
  if (n0 == 0 || n1 == 0) {
    out0.zero_();
    out1.zero_();
    return;
  }
  const auto float_options = q0.options().dtype(torch::kFloat32);

  // Image 0's rows as in AttendHeadMajor. Image 1's column softmax reuses
  // each tile's row weights: exp(s_ij - c) = P_ij * exp(m_i - c), with m_i the
  // row's shift and c a running maximum of the shifts per head, so
  // [exp(m - c) * v0 | exp(m - c)]ᵀ P accumulates image 1's unnormalised
  // output and its column sums with one GEMM and no second exponential. The
  // accumulator is [(Dv+1) x N1] per head: that GEMM's fast orientation.
  torch::Tensor acc1 = torch::zeros({groups, value_dim + 1, n1}, float_options);  // [G x (Dv+1) x N1]
  std::vector<float> running_max(groups, -std::numeric_limits<float>::infinity());
  const int64_t tile = std::min(tile_rows, n0);
  PackedKeys packed = PackKeys(q0, k1t, tile);
  torch::Tensor similarity, weighted, inverse_sums, shifts, row_weights, weighted_values0, column_part, row_pairs;
  for (int64_t begin = 0; begin < n0; begin += tile) {
    const int64_t rows = std::min(tile, n0 - begin);
    if (begin == 0 || rows != tile) {
      similarity = SimilarityBuffer(groups, rows, n1, q0.options(), !packed.Empty());  // [G x T x N1]
      weighted = torch::empty({groups, rows, value_dim}, v1.options());                // [G x T x Dv]
      inverse_sums = torch::empty({groups, rows, 1}, float_options);
      shifts = torch::empty({groups, rows, 1}, float_options);
      row_weights = torch::empty({groups, rows, 1}, float_options);
      if (packed.Empty()) {
        weighted_values0 = torch::empty({groups, rows, value_dim + 1}, v0.options());  // [G x T x (Dv+1)]
        column_part = torch::empty({groups, value_dim + 1, n1}, v0.options());         // [G x (Dv+1) x N1]
      } else {
        packed.row_max = torch::empty({groups, rows}, float_options);
        row_pairs = torch::empty({groups, (rows + 1) / 2, value_dim + 1}, float_options.dtype(torch::kInt32));
      }
    }
    AttendTile(q0.narrow(1, begin, rows), k1t, packed, v1, scale, similarity, weighted, inverse_sums,
               out0.narrow(1, begin, rows), shifts.data_ptr<float>());

    // Per head: the running maximum of the shifts (the accumulator rescaled
    // only when it moves), the tile's row weights exp(m - c) <= 1.
    const float* shift = shifts.data_ptr<float>();
    float* weight = row_weights.data_ptr<float>();
    for (int64_t g = 0; g < groups; ++g) {
      const float* head_shift = shift + g * rows;
      const float tile_max = *std::max_element(head_shift, head_shift + rows);
      if (tile_max > running_max[g]) {
        if (begin > 0) acc1[g].mul_(std::exp(running_max[g] - tile_max));
        running_max[g] = tile_max;
      }
      for (int64_t r = 0; r < rows; ++r) weight[g * rows + r] = std::exp(head_shift[r] - running_max[g]);
    }
    if (!packed.Empty()) {
      AccumulateColumnsWithKernel(v0.narrow(1, begin, rows), row_weights, similarity, row_pairs, acc1);
      continue;
    }
    torch::Tensor scaled_values0 = weighted_values0.narrow(2, 0, value_dim);
    ScaleRowsInto(v0.narrow(1, begin, rows), row_weights, scaled_values0);
    weighted_values0.narrow(2, value_dim, 1).copy_(row_weights);
    if (acc1.scalar_type() == similarity.scalar_type()) {
      acc1.baddbmm_(weighted_values0.transpose(1, 2), similarity);
    } else {
      at::bmm_out(column_part, weighted_values0.transpose(1, 2), similarity);
      AccumulateInto(acc1, column_part);
    }
  }
  const torch::Tensor column_sums = acc1.narrow(1, value_dim, 1);  // [G x 1 x N1]
  // out1 [G x N1 x Dv] = (acc1's value rows / column sums)ᵀ.
  const int threads = std::max(1, at::get_num_threads());
  if (out1.scalar_type() == torch::kBFloat16) {
    NormalizeColumnsTransposed(acc1.data_ptr<float>(), groups, value_dim, n1,
                               reinterpret_cast<uint16_t*>(out1.data_ptr<at::BFloat16>()), out1.stride(0),
                               out1.stride(1), threads);
  } else {
    NormalizeColumnsTransposed(acc1.data_ptr<float>(), groups, value_dim, n1, out1.data_ptr<float>(), out1.stride(0),
                               out1.stride(1), threads);
  }

  // A column whose best row is far below the head's best (sum < e^-30) may
  // have lost its terms to underflow: recompute those columns exactly.
  const torch::Tensor suspect = ~(column_sums.squeeze(1) >= kMinColumnSum);  // [G x N1], NaN included
  if (suspect.any().item<bool>()) {
    const torch::Tensor k1 = k1t.transpose(1, 2).contiguous();  // [G x N1 x D]
    const torch::Tensor q0t = q0.transpose(1, 2).contiguous();  // [G x D x N0]
    for (int64_t g = 0; g < groups; ++g) {
      const torch::Tensor columns = suspect[g].nonzero().squeeze(1);
      if (columns.numel() == 0) continue;
      const torch::Tensor exact = AttendHeadMajor(k1[g].index_select(0, columns).unsqueeze(0), q0t[g].unsqueeze(0),
                                                  v0[g].unsqueeze(0), scale, tile_rows);  // [1 x n x Dv]
      out1[g].index_copy_(0, columns, exact[0]);
    }
  }
}

}  // namespace sceneglue
