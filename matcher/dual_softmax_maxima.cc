#include "matcher/dual_softmax_maxima.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Fixed row partitions with their own column accumulators, merged in order:
// results independent of the thread count (as in the fused Sinkhorn).
constexpr int64_t kRowPartitions = 8;
constexpr float kNegativeLarge = -1e30f;

#define SG_DUAL_SOFTMAX_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// Returns max_j row[j]; column_max[j] = max(column_max[j], row[j]).
SG_DUAL_SOFTMAX_CLONES float RowAndColumnMax(const float* row, int64_t length, float* column_max) {
  float value = kNegativeLarge;
#pragma omp simd reduction(max : value)
  for (int64_t j = 0; j < length; ++j) {
    value = FastMax(value, row[j]);
    column_max[j] = FastMax(column_max[j], row[j]);
  }
  return value;
}

// Returns sum_j exp(row[j] - shift); column_sum[j] += exp(row[j] - column_max[j]).
SG_DUAL_SOFTMAX_CLONES float RowAndColumnExpSums(const float* row, float shift, const float* column_max, int64_t length,
                                                 float* column_sum) {
  float total = 0.0f;
#pragma omp simd reduction(+ : total)
  for (int64_t j = 0; j < length; ++j) {
    total += FastExp(row[j] - shift);
    column_sum[j] += FastExp(row[j] - column_max[j]);
  }
  return total;
}

// With a = 2 row[j] - column_lse[j]: returns max_j a (the row's log P max
// plus its row log-sum-exp); column_best[j] = max(column_best[j], 2 row[j] - row_lse).
SG_DUAL_SOFTMAX_CLONES float LogDualMaxima(const float* row, float row_lse, const float* column_lse, int64_t length,
                                           float* column_best) {
  float value = kNegativeLarge;
#pragma omp simd reduction(max : value)
  for (int64_t j = 0; j < length; ++j) {
    const float twice = 2.0f * row[j];
    value = FastMax(value, twice - column_lse[j]);
    column_best[j] = FastMax(column_best[j], twice - row_lse);
  }
  return value;
}

}  // namespace

void DualSoftmaxMaxima(const float* scores, int64_t m, int64_t n, float* row_max, float* column_max, int num_threads) {
  SG_CHECK(scores != nullptr && row_max != nullptr && column_max != nullptr && m >= 1 && n >= 1,
           "dual softmax maxima: bad matrix ", m, " x ", n);
  SG_CHECK(num_threads >= 1, "dual softmax maxima: num_threads must be >= 1, got ", num_threads);
  const int64_t partitions = std::min<int64_t>(kRowPartitions, m);
  auto row_ptr = [&](int64_t i) { return scores + i * n; };
  auto first_row = [&](int64_t p) { return p * m / partitions; };
  std::vector<float> row_shift(m), row_lse(m);
  std::vector<float> per_partition(partitions * n);
  std::vector<float> column_shift(n, kNegativeLarge), column_lse(n, 0.0f);

  // Sweep 1: row and column maxima (the shifts of the log-sum-exps).
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t p = 0; p < partitions; ++p) {
    float* partial = per_partition.data() + p * n;
    std::fill(partial, partial + n, kNegativeLarge);
    for (int64_t i = first_row(p); i < first_row(p + 1); ++i) row_shift[i] = RowAndColumnMax(row_ptr(i), n, partial);
  }
  for (int64_t p = 0; p < partitions; ++p) {
    for (int64_t j = 0; j < n; ++j) column_shift[j] = FastMax(column_shift[j], per_partition[p * n + j]);
  }
  // Sweep 2: sums of exponentials; every term is at most 1, the largest exactly 1.
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t p = 0; p < partitions; ++p) {
    float* partial = per_partition.data() + p * n;
    std::fill(partial, partial + n, 0.0f);
    for (int64_t i = first_row(p); i < first_row(p + 1); ++i) {
      row_lse[i] =
          row_shift[i] + std::log(RowAndColumnExpSums(row_ptr(i), row_shift[i], column_shift.data(), n, partial));
    }
  }
  for (int64_t j = 0; j < n; ++j) {
    float total = 0.0f;
    for (int64_t p = 0; p < partitions; ++p) total += per_partition[p * n + j];
    column_lse[j] = column_shift[j] + std::log(total);
  }
  // Sweep 3: log P_ij = 2 S_ij - row_lse_i - column_lse_j, maximised per row and per column.
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t p = 0; p < partitions; ++p) {
    float* partial = per_partition.data() + p * n;
    std::fill(partial, partial + n, kNegativeLarge);
    for (int64_t i = first_row(p); i < first_row(p + 1); ++i) {
      row_max[i] = std::exp(LogDualMaxima(row_ptr(i), row_lse[i], column_lse.data(), n, partial) - row_lse[i]);
    }
  }
  for (int64_t j = 0; j < n; ++j) {
    float best = kNegativeLarge;
    for (int64_t p = 0; p < partitions; ++p) best = FastMax(best, per_partition[p * n + j]);
    column_max[j] = std::exp(best - column_lse[j]);
  }
}

}  // namespace sceneglue
