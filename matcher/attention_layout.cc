#include "matcher/attention_layout.h"

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

#define SG_LAYOUT_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

SG_LAYOUT_CLONES void ScaleRow(const float* in, float* out, int64_t cols, float scale) {
#pragma omp simd
  for (int64_t c = 0; c < cols; ++c) out[c] = in[c] * scale;
}
SG_LAYOUT_CLONES void ScaleRow(const uint16_t* in, uint16_t* out, int64_t cols, float scale) {
#pragma omp simd
  for (int64_t c = 0; c < cols; ++c) out[c] = FloatToBfloat16(Bfloat16ToFloat(in[c]) * scale);
}

SG_LAYOUT_CLONES void AccumulateBfloat16Clones(const uint16_t* part, float* acc, int64_t count) {
#pragma omp simd
  for (int64_t i = 0; i < count; ++i) acc[i] += Bfloat16ToFloat(part[i]);
}

template <typename Storage>
void ScaleRowsOf(const Storage* in, StridedRows in_layout, Storage* out, StridedRows out_layout, int64_t groups,
                 int64_t rows, int64_t cols, const float* scales) {
  SG_CHECK(in != nullptr && out != nullptr && scales != nullptr && groups >= 0 && rows >= 0 && cols >= 0,
           "scale rows: bad block ", groups, " x ", rows, " x ", cols);
  SG_CHECK(in_layout.row_stride >= cols && out_layout.row_stride >= cols, "scale rows: row strides ",
           in_layout.row_stride, " / ", out_layout.row_stride, " below ", cols, " columns");
  for (int64_t g = 0; g < groups; ++g) {
    for (int64_t t = 0; t < rows; ++t) {
      ScaleRow(in + g * in_layout.group_stride + t * in_layout.row_stride,
               out + g * out_layout.group_stride + t * out_layout.row_stride, cols, scales[g * rows + t]);
    }
  }
}

SG_LAYOUT_CLONES void AddResidualRow(const float* x, const float* delta, float bias, float* out, int64_t tokens) {
#pragma omp simd
  for (int64_t n = 0; n < tokens; ++n) out[n] = x[n] + (delta[n] + bias);
}
SG_LAYOUT_CLONES void AddResidualRow(const float* x, const uint16_t* delta, float bias, float* out, int64_t tokens) {
#pragma omp simd
  for (int64_t n = 0; n < tokens; ++n) out[n] = x[n] + (Bfloat16ToFloat(delta[n]) + bias);
}

template <typename Storage>
void AddResidualOf(const float* x, const Storage* delta, int64_t delta_row_stride, const float* bias, float* out,
                   int64_t channels, int64_t tokens) {
  SG_CHECK(x != nullptr && delta != nullptr && bias != nullptr && out != nullptr && channels >= 0 && tokens >= 0 &&
               delta_row_stride >= tokens,
           "residual: bad block ", channels, " x ", tokens, " (delta row stride ", delta_row_stride, ")");
  for (int64_t c = 0; c < channels; ++c) {
    AddResidualRow(x + c * tokens, delta + c * delta_row_stride, bias[c], out + c * tokens, tokens);
  }
}

// Blocks of tokens small enough that the block's output rows stay in L1
// while every d of it is written.
constexpr int64_t kTransposeBlock = 64;

template <typename Storage>
__attribute__((always_inline)) inline void TransposeHeadBody(const Storage* in, int64_t in_row_stride, Storage* out,
                                                             int64_t dim, int64_t tokens) {
  for (int64_t begin = 0; begin < tokens; begin += kTransposeBlock) {
    const int64_t end = begin + kTransposeBlock < tokens ? begin + kTransposeBlock : tokens;
    for (int64_t d = 0; d < dim; ++d) {
      const Storage* row = in + d * in_row_stride;
      for (int64_t n = begin; n < end; ++n) out[n * dim + d] = row[n];
    }
  }
}

// The body inlined into each clone, so it is compiled for its instruction set.
SG_LAYOUT_CLONES void TransposeHead(const float* in, int64_t in_row_stride, float* out, int64_t dim, int64_t tokens) {
  TransposeHeadBody(in, in_row_stride, out, dim, tokens);
}
SG_LAYOUT_CLONES void TransposeHead(const uint16_t* in, int64_t in_row_stride, uint16_t* out, int64_t dim,
                                    int64_t tokens) {
  TransposeHeadBody(in, in_row_stride, out, dim, tokens);
}

template <typename Storage>
void TransposeHeadsOf(const Storage* in, int64_t in_head_stride, int64_t in_row_stride, Storage* out, int64_t heads,
                      int64_t dim, int64_t tokens, int num_threads) {
  SG_CHECK(in != nullptr && out != nullptr && heads >= 0 && dim >= 0 && tokens >= 0 && num_threads >= 1,
           "transpose heads: bad block ", heads, " x ", dim, " x ", tokens, " on ", num_threads, " threads");
  // Heads stacked (each its own dim rows) or side by side (each its own
  // tokens columns of every row): either way no two share an element.
  const bool stacked = in_row_stride >= tokens && in_head_stride >= dim * in_row_stride;
  const bool side_by_side = in_head_stride >= tokens && in_row_stride >= (heads - 1) * in_head_stride + tokens;
  SG_CHECK(stacked || side_by_side || (heads <= 1 && in_row_stride >= tokens), "transpose heads: strides ",
           in_head_stride, " / ", in_row_stride, " overlap ", heads, " heads of ", dim, " x ", tokens);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t h = 0; h < heads; ++h) {
    TransposeHead(in + h * in_head_stride, in_row_stride, out + h * tokens * dim, dim, tokens);
  }
}

}  // namespace

void ScaleRows(const float* in, StridedRows in_layout, float* out, StridedRows out_layout, int64_t groups,
               int64_t rows, int64_t cols, const float* scales) {
  ScaleRowsOf(in, in_layout, out, out_layout, groups, rows, cols, scales);
}

void ScaleRows(const uint16_t* in, StridedRows in_layout, uint16_t* out, StridedRows out_layout, int64_t groups,
               int64_t rows, int64_t cols, const float* scales) {
  ScaleRowsOf(in, in_layout, out, out_layout, groups, rows, cols, scales);
}

void AccumulateBfloat16(const uint16_t* part, float* acc, int64_t count) {
  SG_CHECK(count >= 0 && (count == 0 || (part != nullptr && acc != nullptr)), "accumulate: bad block of ", count);
  AccumulateBfloat16Clones(part, acc, count);
}

void AddResidual(const float* x, const float* delta, int64_t delta_row_stride, const float* bias, float* out,
                 int64_t channels, int64_t tokens) {
  AddResidualOf(x, delta, delta_row_stride, bias, out, channels, tokens);
}

void AddResidual(const float* x, const uint16_t* delta, int64_t delta_row_stride, const float* bias, float* out,
                 int64_t channels, int64_t tokens) {
  AddResidualOf(x, delta, delta_row_stride, bias, out, channels, tokens);
}

void TransposeHeads(const float* in, int64_t in_head_stride, int64_t in_row_stride, float* out, int64_t heads,
                    int64_t dim, int64_t tokens, int num_threads) {
  TransposeHeadsOf(in, in_head_stride, in_row_stride, out, heads, dim, tokens, num_threads);
}

void TransposeHeads(const uint16_t* in, int64_t in_head_stride, int64_t in_row_stride, uint16_t* out, int64_t heads,
                    int64_t dim, int64_t tokens, int num_threads) {
  TransposeHeadsOf(in, in_head_stride, in_row_stride, out, heads, dim, tokens, num_threads);
}

}  // namespace sceneglue
