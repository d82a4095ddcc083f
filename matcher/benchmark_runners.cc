#include "matcher/benchmark_runners.h"

#include "util/error.h"
#include "util/thread_count.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <torch/torch.h>

#include "matcher/attention_block.h"
#include "matcher/fused_attention.h"
#include "matcher/optimal_transport.h"
#include "matcher/precision.h"
#include "matcher/sceneglue_model.h"

namespace sceneglue {
namespace {

constexpr int64_t kBenchWidth = 640;
constexpr int64_t kBenchHeight = 480;

torch::Tensor RandomKeypoints(int64_t n) {
  return torch::rand({1, n, 2}) * torch::tensor({kBenchWidth - 1.0f, kBenchHeight - 1.0f});
}

}  // namespace

std::function<void()> MakeSceneGlueForwardRunner(const SceneGlueConfig& config, int num_keypoints,
                                                 const std::string& precision, uint64_t seed, bool fast_engine) {
  torch::set_num_threads(ResolveThreadCount(0).threads);  // libtorch may default to one thread
  torch::manual_seed(seed);
  SceneGlueModel model(config);
  model->eval();
  model->SetInferenceEngine(fast_engine ? InferenceEngine::kFast : InferenceEngine::kReference);
  model->ToInferencePrecision(ScalarTypeOf(ResolvePrecision(ParsePrecision(precision))));
  MatchInput input;
  const int64_t n = num_keypoints;
  input.keypoints0 = RandomKeypoints(n);
  input.keypoints1 = RandomKeypoints(n);
  input.scores0 = torch::rand({1, n});
  input.scores1 = torch::rand({1, n});
  input.descriptors0 = torch::nn::functional::normalize(torch::randn({1, config.descriptor_dim, n}),
                                                        torch::nn::functional::NormalizeFuncOptions().dim(1));
  input.descriptors1 = torch::nn::functional::normalize(torch::randn({1, config.descriptor_dim, n}),
                                                        torch::nn::functional::NormalizeFuncOptions().dim(1));
  input.height0 = input.height1 = kBenchHeight;
  input.width0 = input.width1 = kBenchWidth;
  return [model, input]() mutable {
    torch::NoGradGuard no_grad;
    const MatchOutput out = model->forward(input);
    (void)out.matches0.data_ptr<int64_t>();
  };
}

std::function<void()> MakeSinkhornRunner(int num_keypoints, int iterations, uint64_t seed, bool fused_sinkhorn) {
  torch::set_num_threads(ResolveThreadCount(0).threads);
  torch::manual_seed(seed);
  const torch::Tensor scores = torch::randn({1, num_keypoints, num_keypoints}) * 4;
  const torch::Tensor bin = torch::tensor(1.0f);
  const SinkhornEngine engine = fused_sinkhorn ? SinkhornEngine::kFused : SinkhornEngine::kReference;
  return [scores, bin, iterations, engine]() {
    torch::NoGradGuard no_grad;
    const torch::Tensor z = LogOptimalTransport(scores, bin, iterations, engine);
    (void)z.data_ptr<float>();
  };
}

std::function<void()> MakeAttentionRunner(int num_keypoints, int channels, int heads, const std::string& precision,
                                          int tile_rows, bool fused, uint64_t seed) {
  SG_CHECK(num_keypoints > 0 && heads > 0 && channels % heads == 0 && tile_rows >= 0 && (tile_rows > 0 || !fused),
           "attention benchmark: keypoints ", num_keypoints, " channels ", channels, " heads ", heads, " tile rows ",
           tile_rows, fused ? " (fused)" : "");
  torch::set_num_threads(ResolveThreadCount(0).threads);
  torch::manual_seed(seed);
  const torch::ScalarType type = ScalarTypeOf(ResolvePrecision(ParsePrecision(precision)));
  auto random = [&] { return torch::randn({1, channels / heads, heads, num_keypoints}).to(type); };
  const torch::Tensor q = random(), k = random(), v = random();
  const double scale = 1.0 / std::sqrt(static_cast<double>(channels / heads));
  return [q, k, v, scale, tile_rows, fused]() {
    torch::NoGradGuard no_grad;
    const torch::Tensor out = fused ? FusedMultiHeadAttention(q, k, v, scale, tile_rows)
                                    : MultiHeadAttentionLibtorch(q, k, v, scale, tile_rows);
    (void)out.data_ptr();
  };
}

std::function<void()> MakeCrossAttentionRunner(int num_keypoints, int channels, int heads, const std::string& precision,
                                               int tile_rows, bool shared, uint64_t seed) {
  SG_CHECK(num_keypoints > 0 && heads > 0 && channels % heads == 0 && tile_rows > 0,
           "cross attention benchmark: keypoints ", num_keypoints, " channels ", channels, " heads ", heads,
           " tile rows ", tile_rows);
  torch::set_num_threads(ResolveThreadCount(0).threads);
  torch::manual_seed(seed);
  const torch::ScalarType type = ScalarTypeOf(ResolvePrecision(ParsePrecision(precision)));
  auto random = [&] { return torch::randn({1, channels / heads, heads, num_keypoints}).to(type); };
  const torch::Tensor q0 = random(), k1 = random(), v0 = random(), v1 = random();
  const double scale = 1.0 / std::sqrt(static_cast<double>(channels / heads));
  return [q0, k1, v0, v1, scale, tile_rows, shared]() {
    torch::NoGradGuard no_grad;
    if (shared) {
      const auto out = FusedBidirectionalAttention(q0, k1, v0, v1, scale, tile_rows);
      (void)out.second.data_ptr();
    } else {
      const torch::Tensor out0 = FusedMultiHeadAttention(q0, k1, v1, scale, tile_rows);
      const torch::Tensor out1 = FusedMultiHeadAttention(k1, q0, v0, scale, tile_rows);
      (void)out1.data_ptr();
    }
  };
}

double MeasureGemmGflops(int n, const std::string& precision, int repeats) {
  SG_CHECK(n > 0 && repeats > 0, "gemm benchmark: need n > 0 and repeats > 0");
  const torch::ScalarType type = ScalarTypeOf(ResolvePrecision(ParsePrecision(precision)));
  const torch::Tensor a = torch::randn({n, n}).to(type), b = torch::randn({n, n}).to(type);
  torch::Tensor c = torch::mm(a, b);  // warm-up (oneDNN picks its kernel)
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    c = torch::mm(a, b);
    (void)c.data_ptr();
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::nth_element(seconds.begin(), seconds.begin() + seconds.size() / 2, seconds.end());
  return 2.0 * n * n * static_cast<double>(n) / seconds[seconds.size() / 2] / 1e9;
}

double MeasureBatchedGemmGflops(int batch, int m, int k, int n, const std::string& precision, int repeats) {
  SG_CHECK(batch > 0 && m > 0 && k > 0 && n > 0 && repeats > 0,
           "batched gemm benchmark: sizes and repeats must be > 0");
  const torch::ScalarType type = ScalarTypeOf(ResolvePrecision(ParsePrecision(precision)));
  const torch::Tensor a = torch::randn({batch, m, k}).to(type), b = torch::randn({batch, k, n}).to(type);
  torch::Tensor c = torch::bmm(a, b);  // warm-up
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    at::bmm_out(c, a, b);
    (void)c.data_ptr();
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::nth_element(seconds.begin(), seconds.begin() + seconds.size() / 2, seconds.end());
  return 2.0 * batch * m * static_cast<double>(k) * n / seconds[seconds.size() / 2] / 1e9;
}

}  // namespace sceneglue
