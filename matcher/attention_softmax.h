// The softmax step of the fused attention: rows of a similarity tile turned,
// in place, into unnormalised weights exp(scale * (s - max)), with 1 / sum
// per row returned so the caller scales the (much smaller) attention output
// instead of the tile. float32 or bfloat16 storage, float32 arithmetic.
// Kernels compiled for AVX-512, AVX2 and plain x86-64, picked at run time;
// bfloat16 rows on CPUs with AVX512-BF16 through a kernel of their own.
// Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

// rows: num_rows x cols, row r at rows + r * cols. scale > 0.
// inverse_sums[r] = 1 / sum_j row[j] after the call (of the stored values);
// shifts (optional): shifts[r] = scale * max_j of row r before the call, so
// row[j] = exp(scale * s[j] - shifts[r]).
void ExpShiftRowsInPlace(float* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                         int num_threads, float* shifts = nullptr);
// The same over bfloat16 storage (uint16_t bit patterns, as torch's BFloat16).
void ExpShiftRowsInPlace(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                         int num_threads, float* shifts = nullptr);
// The bfloat16 overload without the AVX512-BF16 kernel: the check of that
// kernel, and what CPUs without the extension run.
void ExpShiftRowsInPlacePortable(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                                 int num_threads, float* shifts = nullptr);
// out[g][t][c] = in[g][t][c] * scales[g * rows + t] for g < groups, t < rows,
// c < cols, rounded once to the storage (as libtorch's mixed-type multiply):
// the softmax's 1 / sum applied to the attention output, and the row weights
// of the bidirectional attention. Strides in elements; rows of cols
// contiguous values. Single-threaded: the output is M/D times smaller than the
// tile, and a parallel region would cost more than it saves.
struct StridedRows {
  int64_t row_stride = 0, group_stride = 0;
};
void ScaleRows(const float* in, StridedRows in_layout, float* out, StridedRows out_layout, int64_t groups,
               int64_t rows, int64_t cols, const float* scales);
void ScaleRows(const uint16_t* in, StridedRows in_layout, uint16_t* out, StridedRows out_layout, int64_t groups,
               int64_t rows, int64_t cols, const float* scales);
// Whether ExpShiftRowsInPlace(uint16_t*, ...) runs the AVX512-BF16 kernel here.
bool AttentionSoftmaxHasAvx512Bf16Kernel();

}  // namespace sceneglue
