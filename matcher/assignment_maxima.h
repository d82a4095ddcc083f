// Each row's and each column's largest entry of an assignment matrix, with
// its first index (torch.max's tie rule), in one read-only sweep (libtorch's
// max over dim 1 of a row-major matrix strides across rows; docs/BENCHMARKS.md
// has the times). Finite inputs (the Sinkhorn's
// log assignment). Kernels as the fused Sinkhorn's (GCC target_clones). Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

// z: rows x cols, row-major with row stride ld >= cols. row_max/row_index [rows],
// column_max/column_index [cols]. rows, cols >= 1; num_threads >= 1. The
// result does not depend on the thread count.
void RowAndColumnArgmax(const float* z, int64_t rows, int64_t cols, int64_t ld, float* row_max, int64_t* row_index,
                        float* column_max, int64_t* column_index, int num_threads);

}  // namespace sceneglue
