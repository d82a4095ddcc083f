// Layout kernels of the fast engine's attention: the row scaling that
// normalises its output, the column accumulator of the bidirectional
// attention, and the per-head transpose of its query and value operands.
// float32 or bfloat16 (uint16_t bit patterns) storage, float32 arithmetic;
// compiled for AVX-512, AVX2 and plain x86-64, picked at run time. Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

// out[g][t][c] = in[g][t][c] * scales[g * rows + t] for g < groups, t < rows,
// c < cols, rounded once to the storage (as libtorch's mixed-type multiply):
// the softmax's 1 / sum applied to the attention output, and the row weights
// of the bidirectional attention. Strides in elements; rows of cols
// contiguous values. Single-threaded: the output is M/D times smaller than the
// tile, and a parallel region would cost more than it saves.
struct StridedRows {
  int64_t row_stride = 0, group_stride = 0;
};
void ScaleRows(const float* in, StridedRows in_layout, float* out, StridedRows out_layout, int64_t groups, int64_t rows,
               int64_t cols, const float* scales);
void ScaleRows(const uint16_t* in, StridedRows in_layout, uint16_t* out, StridedRows out_layout, int64_t groups,
               int64_t rows, int64_t cols, const float* scales);
// acc[i] += part[i] (bfloat16 bits) for i < count: the column accumulator
// of the bidirectional attention. Single-threaded, as ScaleRows.
void AccumulateBfloat16(const uint16_t* part, float* acc, int64_t count);
// out[h][n][d] = in[h * in_head_stride + d * in_row_stride + n] for h < heads,
// d < dim, n < tokens; out contiguous [heads x tokens x dim]: a head's
// [D x N] block of a [C x N] map (head-major channels) as the [N x D]
// operand the attention's GEMMs take; or, with the heads side by side
// (in_head_stride = D, in_row_stride = C), a token-major [N x C] buffer's
// head-major channels as the rows of a [C x N] map. Heads on up to
// num_threads threads.
void TransposeHeads(const float* in, int64_t in_head_stride, int64_t in_row_stride, float* out, int64_t heads,
                    int64_t dim, int64_t tokens, int num_threads);
void TransposeHeads(const uint16_t* in, int64_t in_head_stride, int64_t in_row_stride, uint16_t* out, int64_t heads,
                    int64_t dim, int64_t tokens, int num_threads);

// out[g * out_group_stride + n * out_row_stride + d] = acc[g][d][n] /
// acc[g][dim][n] for g < groups, d < dim, n < tokens, acc contiguous
// [groups x (dim + 1) x tokens] float32 (the bidirectional attention's
// column accumulator, its last row the column sums), out float32 or
// bfloat16 (rounded once): the accumulator normalised and transposed into
// image 1's token-major output in one pass. Heads and token blocks on up to
// num_threads threads.
void NormalizeColumnsTransposed(const float* acc, int64_t groups, int64_t dim, int64_t tokens, float* out,
                                int64_t out_group_stride, int64_t out_row_stride, int num_threads);
void NormalizeColumnsTransposed(const float* acc, int64_t groups, int64_t dim, int64_t tokens, uint16_t* out,
                                int64_t out_group_stride, int64_t out_row_stride, int num_threads);

// The block's residual with its last map's bias: out[c][n] = x[c][n] +
// delta[c * delta_row_stride + n] + bias[c], x and out [channels x tokens]
// float32 (the residual stream), delta float32 or bfloat16. Channels on up to
// num_threads threads (a memory-bound pass: one thread left half the
// bandwidth unused).
void AddResidual(const float* x, const float* delta, int64_t delta_row_stride, const float* bias, float* out,
                 int64_t channels, int64_t tokens, int num_threads);
void AddResidual(const float* x, const uint16_t* delta, int64_t delta_row_stride, const float* bias, float* out,
                 int64_t channels, int64_t tokens, int num_threads);

// out[r * out_row_stride + c] = bfloat16(in[r * in_row_stride + c]) for r <
// rows, c < cols, rounded to nearest even as libtorch's cast (for finite
// values; a NaN may come out as another NaN or infinity): the float32
// residual stream into the block's bfloat16 input rows. Rows on up to
// num_threads threads.
void ConvertRowsToBfloat16(const float* in, int64_t in_row_stride, uint16_t* out, int64_t out_row_stride, int64_t rows,
                           int64_t cols, int num_threads);

}  // namespace sceneglue
