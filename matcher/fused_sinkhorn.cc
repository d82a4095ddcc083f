#include "matcher/fused_sinkhorn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Rows per column-pass block: the block's running column maxima are updated
// once per block, so the pass costs (1 + 1/kBlockRows) exponentials per entry.
constexpr int kBlockRows = 8;
// Columns per column-pass task: kBlockRows rows of it stay in L1.
constexpr int64_t kColumnChunk = 512;
// Below every real score, above -FLT_MAX so that differences stay finite.
constexpr float kNegativeLarge = -1e30f;

#define SG_SINKHORN_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// log sum_j exp(row[j] + v[j]).
SG_SINKHORN_CLONES float RowLogSumExp(const float* row, const float* v, int64_t length) {
  float max_value = kNegativeLarge;
#pragma omp simd reduction(max : max_value)
  for (int64_t j = 0; j < length; ++j) max_value = FastMax(max_value, row[j] + v[j]);
  float sum = 0.0f;
#pragma omp simd reduction(+ : sum)
  for (int64_t j = 0; j < length; ++j) sum += FastExp(row[j] + v[j] - max_value);
  return max_value + std::log(sum);
}

// Online log-sum-exp down columns [begin, end) over the kBlockRows rows of
// `block` (row r at block + r * stride): the running (max, sum of
// exp(x - max)) of every column absorbs the block.
SG_SINKHORN_CLONES void ColumnBlockUpdate(const float* block, int64_t stride, const float* u, int64_t begin,
                                          int64_t end, float* column_max, float* column_sum) {
#pragma omp simd
  for (int64_t j = begin; j < end; ++j) {
    float block_max = column_max[j];
#pragma GCC unroll 8
    for (int r = 0; r < kBlockRows; ++r) block_max = FastMax(block_max, block[r * stride + j] + u[r]);
    float sum = column_sum[j] * FastExp(column_max[j] - block_max);
#pragma GCC unroll 8
    for (int r = 0; r < kBlockRows; ++r) sum += FastExp(block[r * stride + j] + u[r] - block_max);
    column_max[j] = block_max;
    column_sum[j] = sum;
  }
}

// row[j] += shift + v[j].
SG_SINKHORN_CLONES void AddPotentials(float* row, float shift, const float* v, int64_t length) {
#pragma omp simd
  for (int64_t j = 0; j < length; ++j) row[j] += shift + v[j];
}

}  // namespace

void FusedLogSinkhornInPlace(float* couplings, int64_t m, int64_t n, int iterations, int num_threads) {
  SG_CHECK(couplings != nullptr && m >= 0 && n >= 0, "fused sinkhorn: bad matrix ", m, " x ", n);
  SG_CHECK(iterations >= 0 && num_threads >= 1, "fused sinkhorn: iterations ", iterations, " threads ", num_threads);
  const int64_t rows = m + 1, cols = n + 1;
  const float norm = -std::log(static_cast<float>(m + n));
  const float log_mu_dustbin = std::log(static_cast<float>(n)) + norm;
  const float log_nu_dustbin = std::log(static_cast<float>(m)) + norm;
  std::vector<float> u(rows, 0.0f), v(cols, 0.0f);
  std::vector<float> column_max(cols), column_sum(cols);
  // The couplings do not change during the iterations: the last, partial
  // block of rows is copied once into a full block padded with rows whose
  // entries add exp(kNegativeLarge) = 0 and never raise a maximum.
  const int64_t full_blocks = rows / kBlockRows, tail_rows = rows % kBlockRows;
  std::vector<float> tail_block(tail_rows > 0 ? kBlockRows * cols : 0, kNegativeLarge);
  std::copy_n(couplings + full_blocks * kBlockRows * cols, tail_rows * cols, tail_block.data());
  const int64_t num_chunks = (cols + kColumnChunk - 1) / kColumnChunk;
  auto row_ptr = [&](int64_t i) { return couplings + i * cols; };

  for (int it = 0; it < iterations; ++it) {
#pragma omp parallel for num_threads(num_threads) schedule(static)
    for (int64_t i = 0; i < rows; ++i) {
      u[i] = (i < m ? norm : log_mu_dustbin) - RowLogSumExp(row_ptr(i), v.data(), cols);
    }
#pragma omp parallel for num_threads(num_threads) schedule(static)
    for (int64_t c = 0; c < num_chunks; ++c) {
      const int64_t begin = c * kColumnChunk, end = std::min(cols, begin + kColumnChunk);
      std::fill(column_max.begin() + begin, column_max.begin() + end, kNegativeLarge);
      std::fill(column_sum.begin() + begin, column_sum.begin() + end, 0.0f);
      for (int64_t b = 0; b < full_blocks; ++b) {
        ColumnBlockUpdate(row_ptr(b * kBlockRows), cols, u.data() + b * kBlockRows, begin, end, column_max.data(),
                          column_sum.data());
      }
      if (tail_rows > 0) {
        float tail_u[kBlockRows] = {};
        std::copy_n(u.data() + full_blocks * kBlockRows, tail_rows, tail_u);
        ColumnBlockUpdate(tail_block.data(), cols, tail_u, begin, end, column_max.data(), column_sum.data());
      }
      for (int64_t j = begin; j < end; ++j) {
        v[j] = (j < n ? norm : log_nu_dustbin) - (column_max[j] + std::log(column_sum[j]));
      }
    }
  }
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t i = 0; i < rows; ++i) AddPotentials(row_ptr(i), u[i] - norm, v.data(), cols);
}

}  // namespace sceneglue
