#include "matcher/assignment_maxima.h"

#include <algorithm>
#include <limits>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Fixed row partitions with their own column maxima, merged in order: results
// independent of the thread count, first indices kept on ties.
constexpr int64_t kRowPartitions = 8;

#define SG_ARGMAX_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// Updates the column maxima with row i (strictly greater: an earlier row keeps
// a tie) and returns the row's maximum.
SG_ARGMAX_CLONES float ColumnUpdateAndRowMax(const float* row, int64_t cols, int32_t i, float* column_max,
                                             int32_t* column_index) {
  float value = row[0];
#pragma omp simd reduction(max : value)
  for (int64_t j = 0; j < cols; ++j) {
    value = FastMax(value, row[j]);
    const bool greater = row[j] > column_max[j];
    column_max[j] = greater ? row[j] : column_max[j];
    column_index[j] = greater ? i : column_index[j];
  }
  return value;
}

}  // namespace

void RowAndColumnArgmax(const float* z, int64_t rows, int64_t cols, int64_t ld, float* row_max, int64_t* row_index,
                        float* column_max, int64_t* column_index, int num_threads) {
  SG_CHECK(z != nullptr && rows >= 1 && cols >= 1 && ld >= cols && num_threads >= 1,
           "row and column argmax: bad matrix ", rows, " x ", cols, " (row stride ", ld, ") on ", num_threads,
           " threads");
  SG_CHECK(rows <= INT32_MAX, "row and column argmax: ", rows, " rows");
  const int64_t partitions = std::min(kRowPartitions, rows);
  const int64_t rows_per_partition = (rows + partitions - 1) / partitions;
  std::vector<float> partition_max(partitions * cols);
  std::vector<int32_t> partition_index(partitions * cols);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t p = 0; p < partitions; ++p) {
    float* best = partition_max.data() + p * cols;
    int32_t* index = partition_index.data() + p * cols;
    const int64_t begin = p * rows_per_partition, end = std::min(rows, begin + rows_per_partition);
    if (begin >= end) {
      std::fill(best, best + cols, -std::numeric_limits<float>::infinity());
      std::fill(index, index + cols, 0);
      continue;
    }
    std::copy(z + begin * ld, z + begin * ld + cols, best);
    std::fill(index, index + cols, static_cast<int32_t>(begin));
    for (int64_t i = begin; i < end; ++i) {
      const float* row = z + i * ld;
      const float value = ColumnUpdateAndRowMax(row, cols, static_cast<int32_t>(i), best, index);
      row_max[i] = value;
      row_index[i] = std::find(row, row + cols, value) - row;  // the first maximum: in L1 after the sweep
    }
  }
  for (int64_t j = 0; j < cols; ++j) {
    column_max[j] = partition_max[j];
    column_index[j] = partition_index[j];
  }
  for (int64_t p = 1; p < partitions; ++p) {
    const float* best = partition_max.data() + p * cols;
    const int32_t* index = partition_index.data() + p * cols;
    for (int64_t j = 0; j < cols; ++j) {
      if (best[j] > column_max[j]) {
        column_max[j] = best[j];
        column_index[j] = index[j];
      }
    }
  }
}

}  // namespace sceneglue
