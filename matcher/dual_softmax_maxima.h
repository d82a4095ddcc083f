// The maxima of a dual softmax, fused: for scores S [M x N] (row-major
// float32) and P = softmax_rows(S) * softmax_columns(S), each row's and each
// column's largest P, without forming P (the libtorch ops allocate and sweep
// the M x N matrix six times, for the pruning signal of
// matcher/visibility_pruning.h). Three read-only sweeps: the
// row and column maxima, the row and column sums of exponentials, the maxima
// of log P. Kernels as the fused Sinkhorn's (GCC target_clones). Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

// row_max [M] = max_j P_ij, column_max [N] = max_i P_ij. m, n >= 1;
// `num_threads` >= 1 (OpenMP). The result does not depend on the thread count.
void DualSoftmaxMaxima(const float* scores, int64_t m, int64_t n, float* row_max, float* column_max, int num_threads);

}  // namespace sceneglue
