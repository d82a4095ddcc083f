// The fused dual-softmax maxima (the assignment pruning signal) against the
// libtorch formulation, on shapes around its row partitions, with large and
// tiny probabilities, independent of the thread count.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <utility>
#include <vector>

#include "matcher/dual_softmax_maxima.h"

namespace sceneglue {
namespace {

std::pair<torch::Tensor, torch::Tensor> Fused(const torch::Tensor& scores, int threads) {
  const torch::Tensor s = scores.contiguous();
  torch::Tensor row = torch::empty({s.size(0)}), column = torch::empty({s.size(1)});
  DualSoftmaxMaxima(s.data_ptr<float>(), s.size(0), s.size(1), row.data_ptr<float>(), column.data_ptr<float>(),
                    threads);
  return {row, column};
}

TEST(DualSoftmaxMaxima, EqualsTheLibtorchFormulation) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(4);
  const std::vector<std::pair<int64_t, int64_t>> shapes = {{1, 1}, {1, 7}, {7, 1}, {9, 8}, {37, 600}, {513, 1030}};
  for (const auto& [m, n] : shapes) {
    // Similarity-like scores with a planted partner per row: probabilities near 1 and far below.
    torch::Tensor scores = torch::randn({m, n}) * 6 + 25;
    for (int64_t i = 0; i < std::min(m, n); i += 2) scores[i][(i * 7) % n] += 30;
    const torch::Tensor log_p = 2 * scores - scores.logsumexp(1, true) - scores.logsumexp(0, true);
    const torch::Tensor row_reference = std::get<0>(log_p.max(1)).exp();
    const torch::Tensor column_reference = std::get<0>(log_p.max(0)).exp();
    const auto [row, column] = Fused(scores, 2);
    const auto [row1, column1] = Fused(scores, 1);
    EXPECT_TRUE(torch::allclose(row, row_reference, 1e-4, 1e-7)) << m << " x " << n;
    EXPECT_TRUE(torch::allclose(column, column_reference, 1e-4, 1e-7)) << m << " x " << n;
    EXPECT_TRUE(torch::equal(row, row1) && torch::equal(column, column1)) << "thread count changed the result";
    EXPECT_LE(row.max().item<float>(), 1.0f + 1e-5f);
  }
}

TEST(DualSoftmaxMaxima, RejectsEmptyMatrices) {
  float value = 0.0f, row = 0.0f, column = 0.0f;
  EXPECT_THROW(DualSoftmaxMaxima(&value, 0, 1, &row, &column, 1), std::exception);
  EXPECT_THROW(DualSoftmaxMaxima(&value, 1, 1, &row, &column, 0), std::exception);
}

}  // namespace
}  // namespace sceneglue
