#include "matcher/optimal_transport.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "matcher/assignment_maxima.h"
#include "matcher/fused_sinkhorn.h"
#include "util/error.h"

namespace sceneglue {

torch::Tensor EmptyCouplings(int64_t batch, int64_t m, int64_t n) {
  SG_CHECK(batch >= 0 && m > 0 && n > 0, "couplings: bad size ", batch, " x ", m, " x ", n);
  return torch::empty({batch, m + 1, n + 1}, torch::TensorOptions().dtype(torch::kFloat32));
}

torch::Tensor CouplingScores(const torch::Tensor& couplings) {
  return couplings.slice(1, 0, couplings.size(1) - 1).slice(2, 0, couplings.size(2) - 1);
}

void LogOptimalTransportInPlace(torch::Tensor& couplings, const torch::Tensor& dustbin_score, int64_t iterations,
                                SinkhornKernelStorage kernel_storage) {
  SG_CHECK(couplings.dim() == 3 && couplings.scalar_type() == torch::kFloat32 && couplings.is_contiguous() &&
               couplings.device().is_cpu() && couplings.size(1) > 1 && couplings.size(2) > 1,
           "fused sinkhorn: needs a contiguous CPU float32 [B x (M+1) x (N+1)] buffer, got ", couplings.sizes());
  SG_CHECK(!torch::GradMode::is_enabled() || !(couplings.requires_grad() || dustbin_score.requires_grad()),
           "fused sinkhorn: no gradient through the in-place engine");
  const int64_t batch = couplings.size(0), m = couplings.size(1) - 1, n = couplings.size(2) - 1;
  const float alpha = dustbin_score.to(torch::kFloat32).item<float>();
  couplings.slice(1, 0, m).select(2, n).fill_(alpha);
  couplings.select(1, m).fill_(alpha);
  float* data = couplings.data_ptr<float>();
  for (int64_t b = 0; b < batch; ++b) {
    FusedLogSinkhornInPlace(data + b * (m + 1) * (n + 1), m, n, static_cast<int>(iterations),
                            std::max(1, torch::get_num_threads()), nullptr, kernel_storage);
  }
}

torch::Tensor LogOptimalTransport(const torch::Tensor& scores, const torch::Tensor& dustbin_score, int64_t iterations,
                                  SinkhornEngine engine) {
  const torch::Tensor s = scores.to(torch::kFloat32);
  const int64_t batch = s.size(0);
  const int64_t m = s.size(1);
  const int64_t n = s.size(2);
  const auto options = s.options();
  const torch::Tensor alpha = dustbin_score.to(torch::kFloat32);

  const bool needs_grad = torch::GradMode::is_enabled() && (scores.requires_grad() || dustbin_score.requires_grad());
  const bool fusable = s.device().is_cpu() && m > 0 && n > 0 && !needs_grad;
  if (engine == SinkhornEngine::kFused) {
    SG_CHECK(fusable, "fused sinkhorn: needs CPU tensors, no gradient and M, N > 0 (got ", m, " x ", n, ")");
  }
  if (engine == SinkhornEngine::kFused || (engine == SinkhornEngine::kAuto && fusable)) {
    // One [B x (M+1) x (N+1)] buffer filled in place (no concatenation temporaries).
    torch::Tensor z = EmptyCouplings(batch, m, n);
    CouplingScores(z).copy_(s);
    LogOptimalTransportInPlace(z, alpha, iterations);
    return z;
  }

  const torch::Tensor couplings =
      torch::cat({torch::cat({s, alpha.expand({batch, m, 1})}, 2),
                  torch::cat({alpha.expand({batch, 1, n}), alpha.expand({batch, 1, 1})}, 2)},
                 1);  // [B x (M+1) x (N+1)]
  const torch::Tensor ms = torch::tensor(static_cast<float>(m), options);
  const torch::Tensor ns = torch::tensor(static_cast<float>(n), options);
  const torch::Tensor norm = -(ms + ns).log();
  const torch::Tensor log_mu = torch::cat({norm.expand({m}), (ns.log() + norm).reshape({1})});
  const torch::Tensor log_nu = torch::cat({norm.expand({n}), (ms.log() + norm).reshape({1})});
  const torch::Tensor log_mu_b = log_mu.unsqueeze(0).expand({batch, m + 1});
  const torch::Tensor log_nu_b = log_nu.unsqueeze(0).expand({batch, n + 1});

  torch::Tensor u = torch::zeros_like(log_mu_b);
  torch::Tensor v = torch::zeros_like(log_nu_b);
  for (int64_t i = 0; i < iterations; ++i) {
    u = log_mu_b - torch::logsumexp(couplings + v.unsqueeze(1), 2);
    v = log_nu_b - torch::logsumexp(couplings + u.unsqueeze(2), 1);
  }
  return couplings + u.unsqueeze(2) + v.unsqueeze(1) - norm;
}

namespace {

// (max over image 1, its index, max over image 0, its index) of [B x M x N];
// on the CPU in float32 by one sweep per batch item (RowAndColumnArgmax).
std::tuple<torch::Tensor, torch::Tensor, torch::Tensor, torch::Tensor> RowAndColumnMaxima(const torch::Tensor& inner) {
  const int64_t batch = inner.size(0), m = inner.size(1), n = inner.size(2);
  if (!inner.device().is_cpu() || inner.scalar_type() != torch::kFloat32 || inner.stride(2) != 1 || m == 0 || n == 0 ||
      torch::GradMode::is_enabled()) {
    const auto [max0, indices0] = inner.max(2);
    const auto [max1, indices1] = inner.max(1);
    return {max0, indices0, max1, indices1};
  }
  const auto float_options = inner.options(), index_options = inner.options().dtype(torch::kLong);
  torch::Tensor max0 = torch::empty({batch, m}, float_options), indices0 = torch::empty({batch, m}, index_options);
  torch::Tensor max1 = torch::empty({batch, n}, float_options), indices1 = torch::empty({batch, n}, index_options);
  const int threads = std::max(1, at::get_num_threads());
  for (int64_t b = 0; b < batch; ++b) {
    RowAndColumnArgmax(inner[b].data_ptr<float>(), m, n, inner.stride(1), max0[b].data_ptr<float>(),
                       indices0[b].data_ptr<int64_t>(), max1[b].data_ptr<float>(), indices1[b].data_ptr<int64_t>(),
                       threads);
  }
  return {max0, indices0, max1, indices1};
}

}  // namespace

MutualMatches ExtractMutualMatches(const torch::Tensor& log_assignment, double threshold) {
  const int64_t m = log_assignment.size(1) - 1;
  const int64_t n = log_assignment.size(2) - 1;
  const torch::Tensor inner = log_assignment.slice(1, 0, m).slice(2, 0, n);  // [B x M x N]
  const auto [max0, indices0, max1, indices1] = RowAndColumnMaxima(inner);   // over image 1 [B x M], image 0 [B x N]
  const auto index_options = indices0.options();
  const torch::Tensor mutual0 = torch::arange(m, index_options).unsqueeze(0) == indices1.gather(1, indices0);
  const torch::Tensor mutual1 = torch::arange(n, index_options).unsqueeze(0) == indices0.gather(1, indices1);
  const torch::Tensor zero = torch::zeros({}, max0.options());
  const torch::Tensor scores0 = torch::where(mutual0, max0.exp(), zero);
  const torch::Tensor scores1 = torch::where(mutual1, scores0.gather(1, indices1), zero);
  const torch::Tensor valid0 = mutual0 & (scores0 > threshold);
  const torch::Tensor valid1 = mutual1 & valid0.gather(1, indices1);
  const torch::Tensor invalid = torch::full({}, -1, index_options);
  return {torch::where(valid0, indices0, invalid), torch::where(valid1, indices1, invalid), scores0, scores1};
}

}  // namespace sceneglue
