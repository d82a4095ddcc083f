#include "matcher/attention_layout.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <vector>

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
                   int64_t channels, int64_t tokens, int num_threads) {
  SG_CHECK(x != nullptr && delta != nullptr && bias != nullptr && out != nullptr && channels >= 0 && tokens >= 0 &&
               delta_row_stride >= tokens && num_threads >= 1,
           "residual: bad block ", channels, " x ", tokens, " (delta row stride ", delta_row_stride, ") on ",
           num_threads, " threads");
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t c = 0; c < channels; ++c) {
    AddResidualRow(x + c * tokens, delta + c * delta_row_stride, bias[c], out + c * tokens, tokens);
  }
}

SG_LAYOUT_CLONES void ConvertRowToBfloat16(const float* in, uint16_t* out, int64_t cols) {
#pragma omp simd
  for (int64_t c = 0; c < cols; ++c) out[c] = FloatToBfloat16(in[c]);
}

// Blocks of tokens small enough that the block's output rows stay in L1
// while every d of it is written.
constexpr int64_t kTransposeBlock = 64;

// out[n * dim + d] = in[d * in_row_stride + n] for the d < dim, n < tokens of
// one block, element by element (the edges of the vector blocks below).
// (out's rows out_row_stride apart: dim, or wider.)
template <typename Storage>
inline void TransposeScalar(const Storage* in, int64_t in_row_stride, Storage* out, int64_t out_row_stride,
                            int64_t d_begin, int64_t d_end, int64_t n_begin, int64_t n_end) {
  for (int64_t d = d_begin; d < d_end; ++d) {
    const Storage* row = in + d * in_row_stride;
    for (int64_t n = n_begin; n < n_end; ++n) out[n * out_row_stride + d] = row[n];
  }
}

#if defined(__SSE2__)
// 8 x 8 16-bit elements in SSE2 registers (x86-64's baseline): three rounds
// of interleaving, pairs, then quads, then halves; one load and one store per
// row instead of one of each per element (the strided scalar stores ran at
// ~1 element per cycle).
inline void Transpose8x8(const uint16_t* in, int64_t in_row_stride, uint16_t* out, int64_t out_row_stride) {
  __m128i r[8], t[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i * in_row_stride));
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm_unpacklo_epi16(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm_unpackhi_epi16(r[2 * i], r[2 * i + 1]);
  }
  // t[0..1]: rows 0-1 (columns 0-3, 4-7), t[2..3]: rows 2-3, ...
  const __m128i u0 = _mm_unpacklo_epi32(t[0], t[2]), u1 = _mm_unpackhi_epi32(t[0], t[2]);
  const __m128i u2 = _mm_unpacklo_epi32(t[1], t[3]), u3 = _mm_unpackhi_epi32(t[1], t[3]);
  const __m128i u4 = _mm_unpacklo_epi32(t[4], t[6]), u5 = _mm_unpackhi_epi32(t[4], t[6]);
  const __m128i u6 = _mm_unpacklo_epi32(t[5], t[7]), u7 = _mm_unpackhi_epi32(t[5], t[7]);
  // u0: rows 0-3 of columns 0-1, u4: rows 4-7 of columns 0-1, ...
  const __m128i columns[8] = {_mm_unpacklo_epi64(u0, u4), _mm_unpackhi_epi64(u0, u4), _mm_unpacklo_epi64(u1, u5),
                              _mm_unpackhi_epi64(u1, u5), _mm_unpacklo_epi64(u2, u6), _mm_unpackhi_epi64(u2, u6),
                              _mm_unpacklo_epi64(u3, u7), _mm_unpackhi_epi64(u3, u7)};
  for (int i = 0; i < 8; ++i) _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i * out_row_stride), columns[i]);
}

// 4 x 4 floats, the same rounds on 32-bit lanes.
inline void Transpose4x4(const float* in, int64_t in_row_stride, float* out, int64_t out_row_stride) {
  __m128 r0 = _mm_loadu_ps(in), r1 = _mm_loadu_ps(in + in_row_stride), r2 = _mm_loadu_ps(in + 2 * in_row_stride),
         r3 = _mm_loadu_ps(in + 3 * in_row_stride);
  _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
  _mm_storeu_ps(out, r0);
  _mm_storeu_ps(out + out_row_stride, r1);
  _mm_storeu_ps(out + 2 * out_row_stride, r2);
  _mm_storeu_ps(out + 3 * out_row_stride, r3);
}

template <int64_t kSide, typename Storage, typename Kernel>
void TransposeHeadBlocks(const Storage* in, int64_t in_row_stride, Storage* out, int64_t out_row_stride, int64_t dim,
                         int64_t tokens, Kernel kernel) {
  const int64_t dim_blocks = dim - dim % kSide;
  for (int64_t begin = 0; begin < tokens; begin += kTransposeBlock) {
    const int64_t end = std::min(begin + kTransposeBlock, tokens);
    const int64_t vector_end = begin + (end - begin) / kSide * kSide;
    for (int64_t d = 0; d < dim_blocks; d += kSide) {
      for (int64_t n = begin; n < vector_end; n += kSide) {
        kernel(in + d * in_row_stride + n, in_row_stride, out + n * out_row_stride + d, out_row_stride);
      }
    }
    TransposeScalar(in, in_row_stride, out, out_row_stride, 0, dim_blocks, vector_end, end);  // the tokens' tail
    TransposeScalar(in, in_row_stride, out, out_row_stride, dim_blocks, dim, begin, end);     // the dims' tail
  }
}

void TransposeHead(const float* in, int64_t in_row_stride, float* out, int64_t out_row_stride, int64_t dim,
                   int64_t tokens) {
  TransposeHeadBlocks<4>(in, in_row_stride, out, out_row_stride, dim, tokens, Transpose4x4);
}
void TransposeHead(const uint16_t* in, int64_t in_row_stride, uint16_t* out, int64_t out_row_stride, int64_t dim,
                   int64_t tokens) {
  TransposeHeadBlocks<8>(in, in_row_stride, out, out_row_stride, dim, tokens, Transpose8x8);
}
#else
template <typename Storage>
void TransposeHead(const Storage* in, int64_t in_row_stride, Storage* out, int64_t out_row_stride, int64_t dim,
                   int64_t tokens) {
  for (int64_t begin = 0; begin < tokens; begin += kTransposeBlock) {
    TransposeScalar(in, in_row_stride, out, out_row_stride, 0, dim, begin, std::min(begin + kTransposeBlock, tokens));
  }
}
#endif

inline float ToFloatStorage(float value, float*) { return value; }
inline uint16_t ToFloatStorage(float value, uint16_t*) { return FloatToBfloat16(value); }

// out[g][n][d] = acc[g][d][n] / acc[g][dim][n] in blocks of kTransposeBlock
// tokens: the quotients of a block into a [dim x block] tile in L1 (in the
// storage type, rounded once), then the tile transposed into out's rows.
template <typename Storage>
void NormalizeColumnsTransposedOf(const float* acc, int64_t groups, int64_t dim, int64_t tokens, Storage* out,
                                  int64_t out_group_stride, int64_t out_row_stride, int num_threads) {
  SG_CHECK(acc != nullptr && out != nullptr && groups >= 0 && dim >= 0 && tokens >= 0 && num_threads >= 1 &&
               out_row_stride >= dim && (groups <= 1 || out_group_stride >= dim),
           "normalise columns: bad block ", groups, " x ", dim, " x ", tokens, " (out strides ", out_group_stride,
           " / ", out_row_stride, ") on ", num_threads, " threads");
  const int64_t blocks = (tokens + kTransposeBlock - 1) / kTransposeBlock;
#pragma omp parallel num_threads(num_threads)
  {
    std::vector<Storage> tile(dim * kTransposeBlock);
#pragma omp for schedule(static)
    for (int64_t item = 0; item < groups * blocks; ++item) {
      const int64_t g = item / blocks, begin = (item % blocks) * kTransposeBlock;
      const int64_t width = std::min(kTransposeBlock, tokens - begin);
      const float* head = acc + g * (dim + 1) * tokens + begin;
      const float* sums = head + dim * tokens;
      for (int64_t d = 0; d < dim; ++d) {
        const float* row = head + d * tokens;
        Storage* tile_row = tile.data() + d * kTransposeBlock;
        for (int64_t n = 0; n < width; ++n) tile_row[n] = ToFloatStorage(row[n] / sums[n], tile_row);
      }
      TransposeHead(tile.data(), kTransposeBlock, out + g * out_group_stride + begin * out_row_stride, out_row_stride,
                    dim, width);
    }
  }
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
    TransposeHead(in + h * in_head_stride, in_row_stride, out + h * tokens * dim, dim, dim, tokens);
  }
}

}  // namespace

void NormalizeColumnsTransposed(const float* acc, int64_t groups, int64_t dim, int64_t tokens, float* out,
                                int64_t out_group_stride, int64_t out_row_stride, int num_threads) {
  NormalizeColumnsTransposedOf(acc, groups, dim, tokens, out, out_group_stride, out_row_stride, num_threads);
}

void NormalizeColumnsTransposed(const float* acc, int64_t groups, int64_t dim, int64_t tokens, uint16_t* out,
                                int64_t out_group_stride, int64_t out_row_stride, int num_threads) {
  NormalizeColumnsTransposedOf(acc, groups, dim, tokens, out, out_group_stride, out_row_stride, num_threads);
}

void ScaleRows(const float* in, StridedRows in_layout, float* out, StridedRows out_layout, int64_t groups, int64_t rows,
               int64_t cols, const float* scales) {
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
                 int64_t channels, int64_t tokens, int num_threads) {
  AddResidualOf(x, delta, delta_row_stride, bias, out, channels, tokens, num_threads);
}

void AddResidual(const float* x, const uint16_t* delta, int64_t delta_row_stride, const float* bias, float* out,
                 int64_t channels, int64_t tokens, int num_threads) {
  AddResidualOf(x, delta, delta_row_stride, bias, out, channels, tokens, num_threads);
}

void ConvertRowsToBfloat16(const float* in, int64_t in_row_stride, uint16_t* out, int64_t out_row_stride, int64_t rows,
                           int64_t cols, int num_threads) {
  SG_CHECK(in != nullptr && out != nullptr && rows >= 0 && cols >= 0 && in_row_stride >= cols &&
               out_row_stride >= cols && num_threads >= 1,
           "convert rows: bad block ", rows, " x ", cols, " (row strides ", in_row_stride, " / ", out_row_stride,
           ") on ", num_threads, " threads");
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t r = 0; r < rows; ++r) ConvertRowToBfloat16(in + r * in_row_stride, out + r * out_row_stride, cols);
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
