#include "matcher/fused_sinkhorn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Fixed row partitions, each with its own column accumulators, merged in
// order at the end of an iteration: the result does not depend on the
// number of threads.
constexpr int64_t kRowPartitions = 8;
// Below every real score, above -FLT_MAX so that differences stay finite.
constexpr float kNegativeLarge = -1e30f;
// A column sum below this may contain entries that FastExp2 clamped at
// 2^-125 ~ 2e-38 (their share stays under 1e-9 above it): such a
// column's log-sum-exp is recomputed exactly.
constexpr float kMinColumnSum = 1e-25f;

#define SG_SINKHORN_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// The row pass of one row: weights[j] = exp(row[j] + v[j] - shift) with
// shift = max_j (row[j] + v[j]); returns shift, *sum = sum_j weights[j].
// The exponential as 2^((row[j] + v[j] - shift) log2 e): the difference first,
// exact near the maximum.
SG_SINKHORN_CLONES float RowExpWeights(const float* row, const float* v, int64_t length, float* weights,
                                       float* sum) {
  float max_value = kNegativeLarge;
#pragma omp simd reduction(max : max_value)
  for (int64_t j = 0; j < length; ++j) max_value = FastMax(max_value, row[j] + v[j]);
  const float log2e = exp_constants::kLog2e;
  float total = 0.0f;
#pragma omp simd reduction(+ : total)
  for (int64_t j = 0; j < length; ++j) {
    weights[j] = FastExp2((row[j] + v[j] - max_value) * log2e);
    total += weights[j];
  }
  *sum = total;
  return max_value;
}

// accumulator[j] += scale * weights[j].
SG_SINKHORN_CLONES void AccumulateScaled(const float* weights, float scale, int64_t length, float* accumulator) {
#pragma omp simd
  for (int64_t j = 0; j < length; ++j) accumulator[j] += scale * weights[j];
}

// row[j] += shift + v[j].
SG_SINKHORN_CLONES void AddPotentials(float* row, float shift, const float* v, int64_t length) {
#pragma omp simd
  for (int64_t j = 0; j < length; ++j) row[j] += shift + v[j];
}

}  // namespace

// The column pass needs no exponentials of its own: with the row pass's
// E_ij = exp(Z_ij + v_j - r_i), s_i = sum_j E_ij and u_i = log mu_i - r_i - log s_i,
//   sum_i exp(Z_ij + u_i) = exp(-v_j) * sum_i E_ij * mu_i / s_i,
// so v_j <- log nu_j + v_j - log C_j with C_j = sum_i E_ij mu_i / s_i, a
// weighted sum of row weights that are still in cache. One exponential per
// entry and iteration instead of (2 + 1/8) in separate row and column passes.
void FusedLogSinkhornInPlace(float* couplings, int64_t m, int64_t n, int iterations, int num_threads) {
  SG_CHECK(couplings != nullptr && m >= 0 && n >= 0, "fused sinkhorn: bad matrix ", m, " x ", n);
  SG_CHECK(iterations >= 0 && num_threads >= 1, "fused sinkhorn: iterations ", iterations, " threads ", num_threads);
  const int64_t rows = m + 1, cols = n + 1;
  const float norm = -std::log(static_cast<float>(m + n));
  const float log_mu_dustbin = std::log(static_cast<float>(n)) + norm;
  const float log_nu_dustbin = std::log(static_cast<float>(m)) + norm;
  std::vector<float> u(rows, 0.0f), v(cols, 0.0f);
  const int64_t partitions = std::min<int64_t>(kRowPartitions, rows);
  std::vector<float> column_sums(partitions * cols);  // C_j per partition
  auto row_ptr = [&](int64_t i) { return couplings + i * cols; };
  auto log_mu = [&](int64_t i) { return i < m ? norm : log_mu_dustbin; };
  auto log_nu = [&](int64_t j) { return j < n ? norm : log_nu_dustbin; };

  for (int it = 0; it < iterations; ++it) {
#pragma omp parallel num_threads(num_threads)
    {
      std::vector<float> weights(cols);  // one row's E_ij, in L1
#pragma omp for schedule(static)
      for (int64_t p = 0; p < partitions; ++p) {
        float* sums = column_sums.data() + p * cols;
        std::fill(sums, sums + cols, 0.0f);
        for (int64_t i = p * rows / partitions; i < (p + 1) * rows / partitions; ++i) {
          float row_sum;
          const float shift = RowExpWeights(row_ptr(i), v.data(), cols, weights.data(), &row_sum);
          u[i] = log_mu(i) - shift - std::log(row_sum);
          AccumulateScaled(weights.data(), std::exp(log_mu(i)) / row_sum, cols, sums);
        }
      }
    }
#pragma omp parallel for num_threads(num_threads) schedule(static)
    for (int64_t j = 0; j < cols; ++j) {
      float total = 0.0f;
      for (int64_t p = 0; p < partitions; ++p) total += column_sums[p * cols + j];
      if (total >= kMinColumnSum) {
        v[j] = log_nu(j) + v[j] - std::log(total);
      } else {  // every entry of the column far below its row's maximum: exact log-sum-exp
        float max_value = kNegativeLarge;
        for (int64_t i = 0; i < rows; ++i) max_value = FastMax(max_value, row_ptr(i)[j] + u[i]);
        double sum = 0.0;
        for (int64_t i = 0; i < rows; ++i) sum += std::exp(static_cast<double>(row_ptr(i)[j] + u[i] - max_value));
        v[j] = log_nu(j) - (max_value + static_cast<float>(std::log(sum)));
      }
    }
  }
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t i = 0; i < rows; ++i) AddPotentials(row_ptr(i), u[i] - norm, v.data(), cols);
}

}  // namespace sceneglue
