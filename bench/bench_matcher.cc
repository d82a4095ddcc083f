// SceneGlue forward time (default 256-d, 9-layer architecture, random
// weights) at 512 / 1024 / 2048 keypoints per image, fp32 vs bf16, and the
// Sinkhorn cost alone. Results and the command: docs/BENCHMARKS.md.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "matcher/attention_softmax.h"
#include "matcher/benchmark_runners.h"
#include "matcher/bf16_dot_kernels.h"
#include "matcher/fast_math.h"

namespace {

constexpr uint64_t kSeed = 1234;

void BM_SceneGlueForward(benchmark::State& state, const char* precision) {
  const auto run = sceneglue::MakeSceneGlueForwardRunner(sceneglue::SceneGlueConfig{}, static_cast<int>(state.range(0)),
                                                         precision, kSeed,
                                                         /*fast_engine=*/state.range(1) != 0);
  run();  // warm-up: first-call allocations and oneDNN primitive creation
  for (auto _ : state) run();
  state.counters["keypoints"] = static_cast<double>(state.range(0));
}

void BM_Sinkhorn(benchmark::State& state) {
  const auto run = sceneglue::MakeSinkhornRunner(static_cast<int>(state.range(0)), 40, kSeed,
                                                 /*fused_sinkhorn=*/state.range(1) != 0);
  run();
  for (auto _ : state) run();
}

// The machine's bf16 GEMM rate in the same run (the GEMM-bound time of a
// forward is its GEMM FLOPs at this rate): n x n x n, counter GFLOP/s.
void BM_GemmBf16(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  double gflops = 0.0;
  for (auto _ : state) gflops = sceneglue::MeasureGemmGflops(n, "bf16", 3);
  state.counters["GFLOP/s"] = gflops;
}

// The attention's GEMM shapes at 4 heads x head dimension 64, 2,048 keys, a
// tile of 256 queries: similarity [256 x 64]·[64 x 2048] (arg 0) and weighted
// values [256 x 2048]·[2048 x 64] (arg 1); counter GFLOP/s.
void BM_AttentionGemmShapes(benchmark::State& state) {
  const bool values = state.range(0) != 0;
  double gflops = 0.0;
  for (auto _ : state) {
    gflops = values ? sceneglue::MeasureBatchedGemmGflops(4, 256, 2048, 64, "bf16", 50)
                    : sceneglue::MeasureBatchedGemmGflops(4, 256, 64, 2048, "bf16", 50);
  }
  state.counters["GFLOP/s"] = gflops;
}

// The attention softmax over one fast-engine tile in bfloat16: 4 heads x 256
// queries x 2,048 keys. Args: kernel (0 portable, 1 AVX512-BF16, skipped
// where the CPU lacks it), threads. Counter: rows/s. The rows are turned into
// weights in place and stay valid logits, so every iteration does the same work.
void BM_AttentionSoftmaxBf16(benchmark::State& state) {
  const bool avx512_bf16 = state.range(0) != 0;
  const int threads = static_cast<int>(state.range(1));
  if (avx512_bf16 && !sceneglue::AttentionSoftmaxHasAvx512Bf16Kernel()) {
    state.SkipWithError("this CPU has no AVX512-BF16");
    return;
  }
  constexpr int64_t kRows = 4 * 256, kCols = 2048;
  std::vector<uint16_t> tile(kRows * kCols);
  std::mt19937 rng(kSeed);
  std::normal_distribution<float> logit(0.0f, 8.0f);
  for (uint16_t& value : tile) value = sceneglue::FloatToBfloat16(logit(rng));
  std::vector<float> inverse_sums(kRows);
  for (auto _ : state) {
    if (avx512_bf16) {
      sceneglue::ExpShiftRowsInPlace(tile.data(), kRows, kCols, 0.125f, inverse_sums.data(), threads);
    } else {
      sceneglue::ExpShiftRowsInPlacePortable(tile.data(), kRows, kCols, 0.125f, inverse_sums.data(), threads);
    }
    benchmark::DoNotOptimize(inverse_sums.data());
  }
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(kRows), benchmark::Counter::kIsIterationInvariantRate);
}

// The hand-written AVX512-BF16 products over one fast-engine tile of the
// default architecture (4 heads, head dim 64, 512 queries, 2,050 keys), on 2
// threads: arg 0 the similarity with its row maxima; 1 / 2 the bidirectional
// attention's column product (65 output rows, accumulated in float32) over
// rows padded to an odd number of cache lines (as the engine allocates them)
// / unpadded (2,050 keys ~4 KB apart). Counter GFLOP/s; compare
// BM_AttentionGemmShapes (oneDNN). Skipped where the kernels do not run.
void BM_Bfloat16DotKernels(benchmark::State& state) {
  if (!sceneglue::Bfloat16DotKernelsApply()) {
    state.SkipWithError("the bfloat16 dot kernels do not run on this CPU");
    return;
  }
  constexpr int64_t kHeads = 4, kRows = 512, kKeys = 2050, kDim = 64, kPaddedStride = 2080;
  const int mode = static_cast<int>(state.range(0));
  const int64_t stride = mode == 1 ? kPaddedStride : kKeys;
  std::mt19937 rng(kSeed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  auto random_bits = [&](size_t n) {
    std::vector<uint16_t> bits(n);
    for (uint16_t& b : bits) b = sceneglue::FloatToBfloat16(normal(rng));
    return bits;
  };
  const std::vector<uint16_t> queries = random_bits(kHeads * kRows * kDim), keys_t = random_bits(kHeads * kDim * kKeys);
  std::vector<uint16_t> tile = random_bits(kHeads * kRows * stride);
  std::vector<uint32_t> key_pairs(kHeads * kDim / 2 * sceneglue::PaddedKeyCount(kKeys)),
      row_pairs(kHeads * kRows / 2 * (kDim + 1));
  std::vector<float> row_max(kHeads * kRows), accumulator(kHeads * (kDim + 1) * kKeys), weights(kHeads * kRows, 0.5f);
  sceneglue::PackKeyPairs(keys_t.data(), {kKeys, kDim * kKeys}, kHeads, kDim, kKeys, key_pairs.data(), 2);
  sceneglue::PackScaledRowPairs(queries.data(), {kDim, kRows * kDim}, kHeads, kRows, kDim, weights.data(),
                                row_pairs.data(), 2);
  for (auto _ : state) {
    if (mode == 0) {
      sceneglue::SimilarityRowsBfloat16(queries.data(), {kDim, kRows * kDim}, key_pairs.data(), kHeads, kRows, kDim,
                                        kKeys, tile.data(), {stride, kRows * stride}, row_max.data(), 2);
    } else {
      sceneglue::AccumulateColumnProductsBfloat16(row_pairs.data(), kHeads, kDim + 1, kRows, tile.data(),
                                                  {stride, kRows * stride}, kKeys, accumulator.data(), 2);
    }
    benchmark::DoNotOptimize(tile.data());
    benchmark::DoNotOptimize(accumulator.data());
  }
  const double flops = 2.0 * kHeads * kRows * kKeys * (mode == 0 ? kDim : kDim + 1);
  state.counters["GFLOP/s"] = benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

// One attention with 4 heads, bf16: keypoints, queries per tile (0:
// untiled), channels (128 the shipped model, 256 the default architecture).
void BM_Attention(benchmark::State& state, bool fused) {
  const auto run = sceneglue::MakeAttentionRunner(static_cast<int>(state.range(0)), static_cast<int>(state.range(2)), 4,
                                                  "bf16", static_cast<int>(state.range(1)), fused, kSeed);
  run();
  for (auto _ : state) run();
}

// Both directions of a cross attention, 4 heads, bf16: keypoints, tile, channels.
void BM_CrossAttention(benchmark::State& state, bool shared) {
  const auto run =
      sceneglue::MakeCrossAttentionRunner(static_cast<int>(state.range(0)), static_cast<int>(state.range(2)), 4, "bf16",
                                          static_cast<int>(state.range(1)), shared, kSeed);
  run();
  for (auto _ : state) run();
}

}  // namespace

// Second argument: 0 the reference engine / libtorch Sinkhorn, 1 the fast engine / fused Sinkhorn.
BENCHMARK_CAPTURE(BM_SceneGlueForward, fp32, "fp32")
    ->ArgsProduct({{512, 1024, 2048}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SceneGlueForward, bf16, "bf16")
    ->ArgsProduct({{512, 1024, 2048}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();
BENCHMARK(BM_Sinkhorn)->ArgsProduct({{512, 1024, 2048, 4096}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_GemmBf16)->Arg(2048)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_AttentionGemmShapes)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK(BM_AttentionSoftmaxBf16)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Bfloat16DotKernels)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

BENCHMARK_CAPTURE(BM_Attention, libtorch, false)
    ->ArgsProduct({{2048, 4096}, {0, 256}, {128, 256}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Attention, fused, true)
    ->ArgsProduct({{2048, 4096}, {64, 128, 256, 512}, {128, 256}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CrossAttention, two_attentions, false)
    ->ArgsProduct({{2048, 4096}, {256}, {128, 256}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CrossAttention, shared_similarity, true)
    ->ArgsProduct({{2048, 4096}, {128, 256, 512}, {128, 256}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
