#include "matcher/bf16_dot_kernels.h"

#include <cpuid.h>
#include <immintrin.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

#define SG_DOT_BF16 __attribute__((target("avx512f,avx512bw,avx512vl,avx512bf16")))

// Register blocks: the similarity's 6 query rows x 64 keys (24 accumulators,
// 4 key loads and 6 broadcasts per 24 products); the column product's 13
// output rows x 32 columns (26 accumulators; 65 = 5 x 13 for head dim 64).
constexpr int kSimilarityRowBlock = 6;
constexpr int kColumnRowBlock = 13;
constexpr int64_t kColumnBlock = 32;

bool CpuHasAmxBf16() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx)) return false;
  return (edx >> 22) & 1u;  // CPUID.(7,0):EDX[22] = AMX-BF16
}

inline __mmask16 LaneMask16(int64_t valid) {
  return valid >= 16 ? __mmask16(0xFFFF) : valid <= 0 ? __mmask16(0) : __mmask16((1u << valid) - 1u);
}
inline __mmask32 LaneMask32(int64_t valid) {
  return valid >= 32 ? ~__mmask32(0) : valid <= 0 ? __mmask32(0) : __mmask32((1u << valid) - 1u);
}

// R query rows x 64 keys: accumulate over the D/2 pairs, store the rounded
// block (its first `valid` keys) and fold it into each row's running maximum
// (16 lanes per row, reduced by the caller).
template <int R>
SG_DOT_BF16 void SimilarityBlock(const uint32_t* const* query_pairs, const uint32_t* key_pairs, int64_t padded_keys,
                                 int64_t pairs, int64_t valid, uint16_t* const* out, float* running_max) {
  __m512 acc[R][4];
#pragma GCC unroll 8
  for (int i = 0; i < R; ++i)
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) acc[i][c] = _mm512_setzero_ps();
  for (int64_t p = 0; p < pairs; ++p) {
    const uint32_t* b = key_pairs + p * padded_keys;
    const __m512bh b0 = (__m512bh)_mm512_loadu_si512(b), b1 = (__m512bh)_mm512_loadu_si512(b + 16);
    const __m512bh b2 = (__m512bh)_mm512_loadu_si512(b + 32), b3 = (__m512bh)_mm512_loadu_si512(b + 48);
#pragma GCC unroll 8
    for (int i = 0; i < R; ++i) {
      const __m512bh a = (__m512bh)_mm512_set1_epi32(static_cast<int>(query_pairs[i][p]));
      acc[i][0] = _mm512_dpbf16_ps(acc[i][0], a, b0);
      acc[i][1] = _mm512_dpbf16_ps(acc[i][1], a, b1);
      acc[i][2] = _mm512_dpbf16_ps(acc[i][2], a, b2);
      acc[i][3] = _mm512_dpbf16_ps(acc[i][3], a, b3);
    }
  }
#pragma GCC unroll 8
  for (int i = 0; i < R; ++i) {
    __m512 best = _mm512_loadu_ps(running_max + 16 * i);
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
      const __mmask16 lanes = LaneMask16(valid - 16 * c);
      _mm256_mask_storeu_epi16(out[i] + 16 * c, lanes, (__m256i)_mm512_cvtneps_pbh(acc[i][c]));
      best = _mm512_mask_max_ps(best, lanes, best, acc[i][c]);
    }
    _mm512_storeu_ps(running_max + 16 * i, best);
  }
}

// R query rows against keys [begin, begin + 64) of key_pairs.
template <int R>
void SimilarityRows(const uint16_t* queries, int64_t query_stride, const uint32_t* key_pairs, int64_t dim, int64_t keys,
                    int64_t begin, uint16_t* similarity, int64_t similarity_stride, float* running_max) {
  const uint32_t* query_pairs[R];
  uint16_t* out[R];
  for (int i = 0; i < R; ++i) {
    query_pairs[i] = reinterpret_cast<const uint32_t*>(queries + i * query_stride);
    out[i] = similarity + i * similarity_stride + begin;
  }
  SimilarityBlock<R>(query_pairs, key_pairs + begin, PaddedKeyCount(keys), dim / 2, keys - begin, out, running_max);
}

// R output rows x 32 columns of accumulator += Aᵀ P: each P row pair
// interleaved into vdpbf16ps's order by unpacklo/hi (which permutes the
// columns within 128-bit lanes; undone once, at the store).
template <int R>
SG_DOT_BF16 void ColumnBlock(const uint32_t* row_pairs, int64_t out_rows, int64_t rows, const uint16_t* weights,
                             int64_t weights_stride, int64_t valid, float* accumulator, int64_t accumulator_stride) {
  __m512 lo[R], hi[R];
#pragma GCC unroll 16
  for (int i = 0; i < R; ++i) lo[i] = hi[i] = _mm512_setzero_ps();
  const __mmask32 lanes = LaneMask32(valid);
  const int64_t pairs = (rows + 1) / 2;
  for (int64_t p = 0; p < pairs; ++p) {
    const __m512i even = _mm512_maskz_loadu_epi16(lanes, weights + 2 * p * weights_stride);
    const __m512i odd = 2 * p + 1 < rows ? _mm512_maskz_loadu_epi16(lanes, weights + (2 * p + 1) * weights_stride)
                                         : _mm512_setzero_si512();
    const __m512bh b_lo = (__m512bh)_mm512_unpacklo_epi16(even, odd);
    const __m512bh b_hi = (__m512bh)_mm512_unpackhi_epi16(even, odd);
    const uint32_t* a = row_pairs + p * out_rows;
#pragma GCC unroll 16
    for (int i = 0; i < R; ++i) {
      const __m512bh pair = (__m512bh)_mm512_set1_epi32(static_cast<int>(a[i]));
      lo[i] = _mm512_dpbf16_ps(lo[i], pair, b_lo);
      hi[i] = _mm512_dpbf16_ps(hi[i], pair, b_hi);
    }
  }
  // lo's lane 4L + k holds column 8L + k, hi's column 8L + 4 + k (k < 4).
  const __m512i first = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
  const __m512i second = _mm512_setr_epi32(8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
  const __mmask16 lanes0 = LaneMask16(valid), lanes1 = LaneMask16(valid - 16);
#pragma GCC unroll 16
  for (int i = 0; i < R; ++i) {
    float* out = accumulator + i * accumulator_stride;
    const __m512 columns0 = _mm512_permutex2var_ps(lo[i], first, hi[i]);
    const __m512 columns1 = _mm512_permutex2var_ps(lo[i], second, hi[i]);
    _mm512_mask_storeu_ps(out, lanes0, _mm512_add_ps(_mm512_maskz_loadu_ps(lanes0, out), columns0));
    _mm512_mask_storeu_ps(out + 16, lanes1, _mm512_add_ps(_mm512_maskz_loadu_ps(lanes1, out + 16), columns1));
  }
}

template <int R>
void ColumnRows(const uint32_t* row_pairs, int64_t out_rows, int64_t rows, const uint16_t* weights,
                int64_t weights_stride, int64_t cols, float* accumulator, int64_t accumulator_stride) {
  for (int64_t begin = 0; begin < cols; begin += kColumnBlock) {
    ColumnBlock<R>(row_pairs, out_rows, rows, weights + begin, weights_stride, cols - begin, accumulator + begin,
                   accumulator_stride);
  }
}

template <int R>
void ColumnRowsUpTo(int r, const uint32_t* row_pairs, int64_t out_rows, int64_t rows, const uint16_t* weights,
                    int64_t weights_stride, int64_t cols, float* accumulator, int64_t accumulator_stride) {
  if constexpr (R > 1) {
    if (r < R) {
      ColumnRowsUpTo<R - 1>(r, row_pairs, out_rows, rows, weights, weights_stride, cols, accumulator,
                            accumulator_stride);
      return;
    }
  }
  ColumnRows<R>(row_pairs, out_rows, rows, weights, weights_stride, cols, accumulator, accumulator_stride);
}

template <int R>
void SimilarityRowsUpTo(int r, const uint16_t* queries, int64_t query_stride, const uint32_t* key_pairs, int64_t dim,
                        int64_t keys, int64_t begin, uint16_t* similarity, int64_t similarity_stride,
                        float* running_max) {
  if constexpr (R > 1) {
    if (r < R) {
      SimilarityRowsUpTo<R - 1>(r, queries, query_stride, key_pairs, dim, keys, begin, similarity, similarity_stride,
                                running_max);
      return;
    }
  }
  SimilarityRows<R>(queries, query_stride, key_pairs, dim, keys, begin, similarity, similarity_stride, running_max);
}

SG_DOT_BF16 void PackKeyPairsAvx512(const uint16_t* keys_t, int64_t dim, int64_t keys, int64_t row_stride,
                                    uint32_t* key_pairs) {
  const int64_t padded = PaddedKeyCount(keys);
  for (int64_t p = 0; p < dim / 2; ++p) {
    const uint16_t* even = keys_t + 2 * p * row_stride;
    const uint16_t* odd = even + row_stride;
    uint32_t* out = key_pairs + p * padded;
    for (int64_t j = 0; j < padded; j += 16) {
      const __mmask16 lanes = LaneMask16(keys - j);
      const __m512i low = _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lanes, even + j));
      const __m512i high = _mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lanes, odd + j)), 16);
      _mm512_storeu_si512(out + j, _mm512_or_si512(low, high));
    }
  }
}

// 16 bfloat16 (the masked lanes zero) times `weight`, rounded, each in the low half of a 32-bit lane.
SG_DOT_BF16 inline __m512i ScaledBfloat16x16(const uint16_t* source, __mmask16 lanes, float weight) {
  const __m512 x =
      _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lanes, source)), 16));
  return _mm512_cvtepu16_epi32((__m256i)_mm512_cvtneps_pbh(_mm512_mul_ps(x, _mm512_set1_ps(weight))));
}

SG_DOT_BF16 void PackScaledRowPairsAvx512(const uint16_t* values, int64_t value_stride, int64_t rows, int64_t dim,
                                          const float* row_weights, uint32_t* row_pairs) {
  for (int64_t p = 0; p < (rows + 1) / 2; ++p) {
    const bool has_odd = 2 * p + 1 < rows;
    const uint16_t* even = values + 2 * p * value_stride;
    const uint16_t* odd = has_odd ? even + value_stride : even;
    const float weight_even = row_weights[2 * p], weight_odd = has_odd ? row_weights[2 * p + 1] : 0.0f;
    uint32_t* out = row_pairs + p * (dim + 1);
    for (int64_t r = 0; r < dim; r += 16) {
      const __mmask16 lanes = LaneMask16(dim - r);
      const __mmask16 odd_lanes = has_odd ? lanes : __mmask16(0);  // +0, not -0, past the last row
      const __m512i pair = _mm512_or_si512(ScaledBfloat16x16(even + r, lanes, weight_even),
                                           _mm512_slli_epi32(ScaledBfloat16x16(odd + r, odd_lanes, weight_odd), 16));
      _mm512_mask_storeu_epi32(out + r, lanes, pair);
    }
    out[dim] = uint32_t{FloatToBfloat16(weight_even)} | (uint32_t{FloatToBfloat16(weight_odd)} << 16);
  }
}

SG_DOT_BF16 float ReduceMax(const float* lanes) { return _mm512_reduce_max_ps(_mm512_loadu_ps(lanes)); }

}  // namespace

bool Bfloat16DotKernelsApply() {
  static const bool apply = [] {
    const char* forced = std::getenv("SCENEGLUE_BF16_DOT_KERNELS");  // "0": libtorch's GEMMs (for comparisons)
    if (forced != nullptr && std::strcmp(forced, "0") == 0) return false;
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bf16") && !CpuHasAmxBf16();
  }();
  return apply;
}

void PackKeyPairs(const uint16_t* keys_t, StridedRows layout, int64_t heads, int64_t dim, int64_t keys,
                  uint32_t* key_pairs, int num_threads) {
  SG_CHECK(Bfloat16DotKernelsApply(), "bfloat16 dot kernels: not available on this CPU");
  SG_CHECK(keys_t != nullptr && key_pairs != nullptr && heads >= 0 && dim > 0 && dim % 2 == 0 && keys >= 1 &&
               layout.row_stride >= keys && num_threads >= 1,
           "pack key pairs: dim ", dim, " keys ", keys, " row stride ", layout.row_stride);
  const int64_t head_pairs = dim / 2 * PaddedKeyCount(keys);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t h = 0; h < heads; ++h) {
    PackKeyPairsAvx512(keys_t + h * layout.group_stride, dim, keys, layout.row_stride, key_pairs + h * head_pairs);
  }
}

void PackScaledRowPairs(const uint16_t* values, StridedRows value_layout, int64_t heads, int64_t rows, int64_t dim,
                        const float* row_weights, uint32_t* row_pairs, int num_threads) {
  SG_CHECK(Bfloat16DotKernelsApply(), "bfloat16 dot kernels: not available on this CPU");
  SG_CHECK(values != nullptr && row_weights != nullptr && row_pairs != nullptr && heads >= 0 && rows >= 0 && dim >= 1 &&
               value_layout.row_stride >= dim && num_threads >= 1,
           "pack scaled row pairs: rows ", rows, " dim ", dim, " stride ", value_layout.row_stride);
  const int64_t head_pairs = (rows + 1) / 2 * (dim + 1);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t h = 0; h < heads; ++h) {
    PackScaledRowPairsAvx512(values + h * value_layout.group_stride, value_layout.row_stride, rows, dim,
                             row_weights + h * rows, row_pairs + h * head_pairs);
  }
}

namespace {

// Key blocks outside, rows inside: a block's 8 KB of key pairs stays in L1
// for every row block of the head.
void SimilarityRowsOfHead(const uint16_t* queries, int64_t query_stride, const uint32_t* key_pairs, int64_t rows,
                          int64_t dim, int64_t keys, uint16_t* similarity, int64_t similarity_stride, float* row_max) {
  std::vector<float> running_max(16 * rows, -std::numeric_limits<float>::infinity());
  for (int64_t key = 0; key < keys; key += kSimilarityKeyBlock) {
    for (int64_t begin = 0; begin < rows; begin += kSimilarityRowBlock) {
      const int block = static_cast<int>(std::min<int64_t>(kSimilarityRowBlock, rows - begin));
      SimilarityRowsUpTo<kSimilarityRowBlock>(block, queries + begin * query_stride, query_stride, key_pairs, dim, keys,
                                              key, similarity + begin * similarity_stride, similarity_stride,
                                              running_max.data() + 16 * begin);
    }
  }
  // Rounding is monotone: the rounded maximum is the maximum of the stored values.
  for (int64_t r = 0; r < rows; ++r) {
    row_max[r] = Bfloat16ToFloat(FloatToBfloat16(ReduceMax(running_max.data() + 16 * r)));
  }
}

}  // namespace

void SimilarityRowsBfloat16(const uint16_t* queries, StridedRows query_layout, const uint32_t* key_pairs, int64_t heads,
                            int64_t rows, int64_t dim, int64_t keys, uint16_t* similarity,
                            StridedRows similarity_layout, float* row_max, int num_threads) {
  SG_CHECK(Bfloat16DotKernelsApply(), "bfloat16 dot kernels: not available on this CPU");
  SG_CHECK(queries != nullptr && key_pairs != nullptr && similarity != nullptr && row_max != nullptr && heads >= 0 &&
               rows >= 0 && dim > 0 && dim % 2 == 0 && keys >= 1 && query_layout.row_stride >= dim &&
               similarity_layout.row_stride >= keys && num_threads >= 1,
           "similarity rows: rows ", rows, " dim ", dim, " keys ", keys, " strides ", query_layout.row_stride, ", ",
           similarity_layout.row_stride);
  // Blocks of query rows of each head over the threads.
  constexpr int64_t kRowsPerItem = 128;
  const int64_t chunks = (rows + kRowsPerItem - 1) / kRowsPerItem, head_pairs = dim / 2 * PaddedKeyCount(keys);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t item = 0; item < heads * chunks; ++item) {
    const int64_t h = item / chunks, first = (item % chunks) * kRowsPerItem;
    SimilarityRowsOfHead(queries + h * query_layout.group_stride + first * query_layout.row_stride,
                         query_layout.row_stride, key_pairs + h * head_pairs, std::min(kRowsPerItem, rows - first), dim,
                         keys, similarity + h * similarity_layout.group_stride + first * similarity_layout.row_stride,
                         similarity_layout.row_stride, row_max + h * rows + first);
  }
}

void AccumulateColumnProductsBfloat16(const uint32_t* row_pairs, int64_t heads, int64_t out_rows, int64_t rows,
                                      const uint16_t* weights, StridedRows weights_layout, int64_t cols,
                                      float* accumulator, int num_threads) {
  SG_CHECK(Bfloat16DotKernelsApply(), "bfloat16 dot kernels: not available on this CPU");
  SG_CHECK(row_pairs != nullptr && weights != nullptr && accumulator != nullptr && heads >= 0 && out_rows >= 1 &&
               rows >= 0 && cols >= 0 && weights_layout.row_stride >= cols && num_threads >= 1,
           "column products: out rows ", out_rows, " rows ", rows, " cols ", cols, " stride ",
           weights_layout.row_stride);
  if (rows == 0 || cols == 0) return;
  // Column blocks of each head over the threads.
  constexpr int64_t kColumnsPerItem = 8 * kColumnBlock;
  const int64_t chunks = (cols + kColumnsPerItem - 1) / kColumnsPerItem, head_pairs = (rows + 1) / 2 * out_rows;
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t item = 0; item < heads * chunks; ++item) {
    const int64_t h = item / chunks, first = (item % chunks) * kColumnsPerItem;
    const int64_t count = std::min(kColumnsPerItem, cols - first);
    for (int64_t begin = 0; begin < out_rows; begin += kColumnRowBlock) {
      const int block = static_cast<int>(std::min<int64_t>(kColumnRowBlock, out_rows - begin));
      ColumnRowsUpTo<kColumnRowBlock>(block, row_pairs + h * head_pairs + begin, out_rows, rows,
                                      weights + h * weights_layout.group_stride + first, weights_layout.row_stride,
                                      count, accumulator + (h * out_rows + begin) * cols + first, cols);
    }
  }
}

}  // namespace sceneglue
