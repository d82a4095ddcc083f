// Hand-written AVX512-BF16 (vdpbf16ps) products for the fused attention's
// two GEMMs whose shapes oneDNN runs far from its peak on CPUs without AMX:
// the similarity tile (depth = head dim 64, with a separate pass for the row
// maxima there) and image 1's column product of the bidirectional attention
// (65 output rows, then a second pass to accumulate in float32); their rates
// are in docs/BENCHMARKS.md. Both keep their accumulators in registers and
// fold in the pass that followed. Single-threaded per call (the caller splits
// heads and blocks over its threads). Torch-free; bfloat16 as uint16_t bits.
#pragma once

#include <cstdint>

#include "matcher/attention_layout.h"

namespace sceneglue {

// True where these kernels run and beat libtorch's GEMMs: AVX512-BF16 (and
// BW/VL) without AMX (oneDNN's AMX tiles are several times faster).
bool Bfloat16DotKernelsApply();
// Keys per block of SimilarityRowsBfloat16; PackKeyPairs pads to a multiple.
constexpr int64_t kSimilarityKeyBlock = 64;
inline int64_t PaddedKeyCount(int64_t keys) {
  return (keys + kSimilarityKeyBlock - 1) / kSimilarityKeyBlock * kSimilarityKeyBlock;
}

// The calls below run on `heads` heads, each `layout`'s group_stride apart,
// split over num_threads (OpenMP).

// keys_t [D x M] per head (row d at + d * row_stride) -> key_pairs
// [D/2 x PaddedKeyCount(M)] per head (heads D/2 * PaddedKeyCount(M) apart),
// 32-bit pairs (k[2i][j], k[2i+1][j]), zero past M: vdpbf16ps's operand
// order. D even.
void PackKeyPairs(const uint16_t* keys_t, StridedRows layout, int64_t heads, int64_t dim, int64_t keys,
                  uint32_t* key_pairs, int num_threads);

// similarity [T x M] = queries [T x D] · keysᵀ per head, rounded to bfloat16
// (nearest even); row_max[h * T + t] = the largest stored value of row t.
// key_pairs from PackKeyPairs(D, M). D even, M >= 1.
void SimilarityRowsBfloat16(const uint16_t* queries, StridedRows query_layout, const uint32_t* key_pairs, int64_t heads,
                            int64_t rows, int64_t dim, int64_t keys, uint16_t* similarity,
                            StridedRows similarity_layout, float* row_max, int num_threads);

// row_pairs [ceil(T/2) x (D+1)] per head (heads ceil(T/2) * (D+1) apart)
// for AccumulateColumnProductsBfloat16, from values [T x D] and row_weights
// [heads x T]: A[t][r] = bfloat16(values[t][r] * row_weights[t]) for r < D,
// A[t][D] = bfloat16(row_weights[t]) (the column sums' row), rounded to
// nearest even; the last pair's high half zero when T is odd.
void PackScaledRowPairs(const uint16_t* values, StridedRows value_layout, int64_t heads, int64_t rows, int64_t dim,
                        const float* row_weights, uint32_t* row_pairs, int num_threads);

// accumulator [R x M] (float32, contiguous, heads R * M apart) += Aᵀ P per
// head, P [T x M] bfloat16 (weights_layout), A [T x R] as row_pairs from
// PackScaledRowPairs (R = D + 1).
void AccumulateColumnProductsBfloat16(const uint32_t* row_pairs, int64_t heads, int64_t out_rows, int64_t rows,
                                      const uint16_t* weights, StridedRows weights_layout, int64_t cols,
                                      float* accumulator, int num_threads);

}  // namespace sceneglue
