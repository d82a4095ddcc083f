// The fused Sinkhorn kernel against the libtorch reference: the same log
// assignment (to float rounding) on shapes around its partition edges,
// the same mutual matches, independence of the thread count, and the
// reference kept wherever a gradient is needed.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "matcher/assignment_maxima.h"
#include "matcher/fused_sinkhorn.h"
#include "matcher/optimal_transport.h"
#include "util/error.h"

namespace sceneglue {
namespace {

double MaxAbsDifference(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

TEST(FusedSinkhorn, EqualsTheReferenceAcrossShapes) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  // Fewer rows than the 8 row partitions, more, and rows not divisible by them.
  const std::vector<std::pair<int64_t, int64_t>> shapes = {{1, 1},    {3, 5},    {7, 8},     {8, 9},
                                                           {37, 600}, {600, 37}, {513, 1030}};
  const torch::Tensor bin = torch::tensor(1.3f);
  for (const auto& [m, n] : shapes) {
    const torch::Tensor scores = torch::randn({2, m, n}) * 4;  // a batch of 2: each its own transport
    for (const int64_t iterations : {0, 1, 20}) {
      const torch::Tensor reference = LogOptimalTransport(scores, bin, iterations, SinkhornEngine::kReference);
      const torch::Tensor fused = LogOptimalTransport(scores, bin, iterations, SinkhornEngine::kFused);
      ASSERT_EQ(fused.sizes(), reference.sizes());
      EXPECT_LT(MaxAbsDifference(fused, reference), 1e-4) << m << " x " << n << ", " << iterations << " iterations";
    }
  }
}

TEST(FusedSinkhorn, LargeScoresStayFiniteAndAgree) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(4);
  const torch::Tensor scores = torch::randn({1, 200, 300}) * 60;  // exp of these overflows without the max shift
  const torch::Tensor bin = torch::tensor(-2.0f);
  const torch::Tensor reference = LogOptimalTransport(scores, bin, 20, SinkhornEngine::kReference);
  const torch::Tensor fused = LogOptimalTransport(scores, bin, 20, SinkhornEngine::kFused);
  EXPECT_TRUE(torch::isfinite(fused).all().item<bool>());
  EXPECT_LT(MaxAbsDifference(fused, reference), 1e-3 * reference.abs().max().item<double>());
}

// Plain double-precision log-domain Sinkhorn on a raw [(M+1) x (N+1)]
// coupling matrix with the kernel's marginals (the last row and column are
// the dustbins), returning what the kernel leaves in the matrix.
std::vector<double> ReferenceLogSinkhorn(const std::vector<float>& z, int64_t m, int64_t n, int iterations) {
  const int64_t rows = m + 1, cols = n + 1;
  const double norm = -std::log(static_cast<double>(m + n));
  std::vector<double> u(rows, 0.0), v(cols, 0.0), out(z.size());
  auto lse = [](const std::vector<double>& x) {
    const double top = *std::max_element(x.begin(), x.end());
    double sum = 0.0;
    for (double e : x) sum += std::exp(e - top);
    return top + std::log(sum);
  };
  for (int it = 0; it < iterations; ++it) {
    for (int64_t i = 0; i < rows; ++i) {
      std::vector<double> x(cols);
      for (int64_t j = 0; j < cols; ++j) x[j] = z[i * cols + j] + v[j];
      u[i] = (i < m ? norm : std::log(static_cast<double>(n)) + norm) - lse(x);
    }
    for (int64_t j = 0; j < cols; ++j) {
      std::vector<double> x(rows);
      for (int64_t i = 0; i < rows; ++i) x[i] = z[i * cols + j] + u[i];
      v[j] = (j < n ? norm : std::log(static_cast<double>(m)) + norm) - lse(x);
    }
  }
  for (int64_t i = 0; i < rows; ++i) {
    for (int64_t j = 0; j < cols; ++j) out[i * cols + j] = z[i * cols + j] + u[i] + v[j] - norm;
  }
  return out;
}

// Columns whose every entry, dustbin row included, sits hundreds of nats
// below its row's maximum: the kernel's sum of row weights for them
// underflows (FastExp2 clamps at 2^-125), and it recomputes their
// log-sum-exp exactly instead.
TEST(FusedSinkhorn, ColumnsFarBelowEveryRowAreRecomputedExactly) {
  const int64_t m = 150, n = 120, cols = n + 1;
  torch::manual_seed(6);
  const torch::Tensor random = torch::randn({(m + 1) * cols}) * 3;
  std::vector<float> z(random.data_ptr<float>(), random.data_ptr<float>() + random.numel());
  for (int64_t i = 0; i <= m; ++i) {
    for (int64_t j = 0; j < 10; ++j) z[i * cols + j] -= 300.0f;
  }
  for (const int iterations : {1, 3, 20}) {
    std::vector<float> fused = z;
    FusedSinkhornStats stats;
    FusedLogSinkhornInPlace(fused.data(), m, n, iterations, 2, &stats);
    // The first iteration's far columns get their exact log-sum-exp; after it their potentials
    // are so large that the scaled row sums would underflow: the log domain takes over.
    EXPECT_GE(stats.exact_columns, 10) << iterations << " iterations";
    EXPECT_EQ(stats.scaling_iterations + stats.log_domain_iterations, iterations);
    if (iterations > 1) {
      EXPECT_GT(stats.log_domain_iterations, 0) << iterations << " iterations";
    }
    const std::vector<double> reference = ReferenceLogSinkhorn(z, m, n, iterations);
    double max_difference = 0.0;
    for (size_t k = 0; k < z.size(); ++k) {
      ASSERT_TRUE(std::isfinite(fused[k])) << k << ", " << iterations << " iterations";
      max_difference = std::max(max_difference, std::abs(fused[k] - reference[k]));
    }
    EXPECT_LT(max_difference, 1e-3) << iterations << " iterations";
  }
}

// Scores in a matcher's range: every iteration runs on the kept kernel
// (no exponential per entry), and the result is the double-precision
// log-domain Sinkhorn's.
TEST(FusedSinkhorn, OrdinaryScoresRunAsScalingIterations) {
  const int64_t m = 300, n = 411, iterations = 20;
  torch::manual_seed(8);
  const torch::Tensor random = torch::randn({(m + 1) * (n + 1)}) * 4;
  const std::vector<float> z(random.data_ptr<float>(), random.data_ptr<float>() + random.numel());
  std::vector<float> fused = z;
  FusedSinkhornStats stats;
  FusedLogSinkhornInPlace(fused.data(), m, n, iterations, 2, &stats);
  EXPECT_EQ(stats.scaling_iterations, iterations);
  EXPECT_EQ(stats.log_domain_iterations, 0);
  EXPECT_EQ(stats.exact_columns, 0);
  const std::vector<double> reference = ReferenceLogSinkhorn(z, m, n, iterations);
  double max_difference = 0.0;
  for (size_t k = 0; k < z.size(); ++k) max_difference = std::max(max_difference, std::abs(fused[k] - reference[k]));
  EXPECT_LT(max_difference, 1e-4);
}

// The bfloat16 kernel (what the bfloat16 engine uses): the same iterations,
// log P within 1% of the double-precision Sinkhorn (measured 0.0056 here:
// the 2^-9 roundings of a peaky row's few large entries add up in its
// potential over the iterations), and the same mutual matches as the
// float32 kernel.
TEST(FusedSinkhorn, Bfloat16KernelStaysWithinItsRounding) {
  if (!__builtin_cpu_supports("avx512bw") || !__builtin_cpu_supports("avx512vl")) {
    GTEST_SKIP() << "this CPU has no AVX-512 BW/VL: the bfloat16 kernel falls back to float32";
  }
  // Matcher-like scores: a planted partner per row of the first 250 (a peaky row, where one rounded entry
  // weighs most) over noise; 411 columns (no multiple of the 64-entry steps).
  const int64_t m = 300, n = 411, iterations = 40;
  torch::manual_seed(9);
  torch::Tensor scores = torch::randn({m + 1, n + 1}) * 2;
  for (int64_t i = 0; i < 250; ++i) scores[i][(7 * i) % n] += 12.0f;
  const std::vector<float> z(scores.data_ptr<float>(), scores.data_ptr<float>() + scores.numel());
  std::vector<float> as_float = z, as_bfloat16 = z;
  FusedSinkhornStats float_stats, bfloat16_stats;
  FusedLogSinkhornInPlace(as_float.data(), m, n, iterations, 2, &float_stats, SinkhornKernelStorage::kFloat32);
  FusedLogSinkhornInPlace(as_bfloat16.data(), m, n, iterations, 2, &bfloat16_stats, SinkhornKernelStorage::kBfloat16);
  EXPECT_FALSE(float_stats.bfloat16_kernel);
  EXPECT_TRUE(bfloat16_stats.bfloat16_kernel);
  EXPECT_EQ(bfloat16_stats.scaling_iterations, iterations);
  const std::vector<double> reference = ReferenceLogSinkhorn(z, m, n, iterations);
  double max_difference = 0.0, float_difference = 0.0;
  for (size_t k = 0; k < z.size(); ++k) {
    max_difference = std::max(max_difference, std::abs(as_bfloat16[k] - reference[k]));
    float_difference = std::max(float_difference, std::abs(as_float[k] - reference[k]));
  }
  EXPECT_LT(float_difference, 1e-4);
  EXPECT_LT(max_difference, 1e-2);
  EXPECT_GT(max_difference, float_difference);  // the rounding is there (the test would see a float32 kernel)
  const auto shape = std::vector<int64_t>{1, m + 1, n + 1};
  const MutualMatches float_matches = ExtractMutualMatches(torch::from_blob(as_float.data(), shape).clone(), 0.2);
  const MutualMatches bfloat16_matches = ExtractMutualMatches(torch::from_blob(as_bfloat16.data(), shape).clone(), 0.2);
  EXPECT_GE((float_matches.matches0 >= 0).sum().item<int64_t>(), 200);
  EXPECT_TRUE(torch::equal(float_matches.matches0, bfloat16_matches.matches0));
}

TEST(FusedSinkhorn, SameMutualMatchesAsTheReference) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(5);
  // Scores with a planted permutation, as a matcher's would have.
  const int64_t n = 400;
  const torch::Tensor perm = torch::randperm(n);
  torch::Tensor scores = torch::randn({1, n, n});
  scores.index_put_({0, torch::arange(n), perm}, 4 + torch::rand({n}) * 8);
  const torch::Tensor bin = torch::tensor(2.0f);
  const MutualMatches reference =
      ExtractMutualMatches(LogOptimalTransport(scores, bin, 20, SinkhornEngine::kReference), 0.2);
  const MutualMatches fused = ExtractMutualMatches(LogOptimalTransport(scores, bin, 20, SinkhornEngine::kFused), 0.2);
  EXPECT_GT((reference.matches0 >= 0).sum().item<int64_t>(), n / 4);
  EXPECT_TRUE(torch::equal(fused.matches0, reference.matches0));
  EXPECT_TRUE(torch::equal(fused.matches1, reference.matches1));
  EXPECT_LT(MaxAbsDifference(fused.matching_scores0, reference.matching_scores0), 1e-4);
}

TEST(AssignmentMaxima, RowAndColumnArgmaxEqualsTorchMaxWithItsTieRule) {
  torch::manual_seed(7);
  // Small integers: many ties, which torch.max resolves to the first index. Rows of a
  // strided view (the inner block of a [(M+1) x (N+1)] assignment), row counts around
  // the 8 partitions.
  for (const int64_t m : {1, 7, 9, 300}) {
    const int64_t n = 131;
    const torch::Tensor full = torch::randint(-4, 5, {m + 1, n + 1}).to(torch::kFloat32);
    const torch::Tensor inner = full.slice(0, 0, m).slice(1, 0, n);
    const auto [row_max, row_index] = inner.max(1);
    const auto [column_max, column_index] = inner.max(0);
    for (const int threads : {1, 2}) {
      std::vector<float> rmax(m), cmax(n);
      std::vector<int64_t> rindex(m), cindex(n);
      RowAndColumnArgmax(inner.data_ptr<float>(), m, n, n + 1, rmax.data(), rindex.data(), cmax.data(), cindex.data(),
                         threads);
      SCOPED_TRACE(std::to_string(m) + " rows, " + std::to_string(threads) + " threads");
      for (int64_t i = 0; i < m; ++i) {
        ASSERT_EQ(rmax[i], row_max[i].item<float>()) << "row " << i;
        ASSERT_EQ(rindex[i], row_index[i].item<int64_t>()) << "row " << i;
      }
      for (int64_t j = 0; j < n; ++j) {
        ASSERT_EQ(cmax[j], column_max[j].item<float>()) << "column " << j;
        ASSERT_EQ(cindex[j], column_index[j].item<int64_t>()) << "column " << j;
      }
    }
  }
  float value = 0.0f;
  int64_t index = 0;
  EXPECT_THROW(RowAndColumnArgmax(&value, 1, 2, 1, &value, &index, &value, &index, 1), std::exception);  // ld < cols
}

TEST(FusedSinkhorn, ResultDoesNotDependOnTheThreadCount) {
  torch::manual_seed(6);
  const int64_t m = 300, n = 1100;
  const torch::Tensor couplings = torch::randn({m + 1, n + 1}) * 3;
  torch::Tensor one = couplings.clone(), two = couplings.clone();
  FusedLogSinkhornInPlace(one.data_ptr<float>(), m, n, 10, 1);
  FusedLogSinkhornInPlace(two.data_ptr<float>(), m, n, 10, 2);
  EXPECT_TRUE(torch::equal(one, two));
  EXPECT_THROW(FusedLogSinkhornInPlace(one.data_ptr<float>(), m, n, 10, 0), Error);
}

TEST(FusedSinkhorn, GradientsUseTheReference) {
  torch::manual_seed(7);
  const torch::Tensor scores = (torch::randn({1, 20, 30}) * 2).requires_grad_(true);
  const torch::Tensor bin = torch::tensor(1.0f).requires_grad_(true);
  EXPECT_THROW(LogOptimalTransport(scores, bin, 5, SinkhornEngine::kFused), Error);
  const torch::Tensor z = LogOptimalTransport(scores, bin, 5);  // auto: the reference, differentiable
  z.slice(1, 0, 20).slice(2, 0, 30).exp().sum().backward();
  ASSERT_TRUE(scores.grad().defined());
  EXPECT_GT(scores.grad().abs().sum().item<double>(), 0.0);
  // The same call without gradients takes the fused path and agrees.
  torch::NoGradGuard no_grad;
  EXPECT_LT(MaxAbsDifference(LogOptimalTransport(scores, bin, 5), z.detach()), 1e-4);
}

}  // namespace
}  // namespace sceneglue
