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
void ExpShiftRowsInPlace(float* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums, int num_threads,
                         float* shifts = nullptr);
// The same over bfloat16 storage (uint16_t bit patterns, as torch's BFloat16).
void ExpShiftRowsInPlace(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                         int num_threads, float* shifts = nullptr);
// The bfloat16 overload without the AVX512-BF16 kernel: the check of that
// kernel, and what CPUs without the extension run.
void ExpShiftRowsInPlacePortable(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                                 int num_threads, float* shifts = nullptr);
// Whether ExpShiftRowsInPlace(uint16_t*, ...) runs the AVX512-BF16 kernel here.
bool AttentionSoftmaxHasAvx512Bf16Kernel();
// The AVX512-BF16 bfloat16 kernel (only where AttentionSoftmaxHasAvx512Bf16Kernel())
// with each row's maximum given (row_max[r], as the similarity kernel found it:
// no pass to find it) and rows row_stride apart.
void ExpShiftRowsInPlaceFromMaxima(uint16_t* rows, int64_t num_rows, int64_t cols, int64_t row_stride, float scale,
                                   const float* row_max, float* inverse_sums, int num_threads, float* shifts = nullptr);

}  // namespace sceneglue
