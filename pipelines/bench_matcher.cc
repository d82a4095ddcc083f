// `sceneglue bench matcher`: the time of one SceneGlue pair on this machine,
// with what it depends on printed beside it (CPU, threads, the measured GEMM
// rate, peak memory), so a number can be compared with one from elsewhere.
#include "pipelines/bench_matcher.h"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <random>
#include <vector>
#include "features/random_features.h"
#include "matcher/benchmark_runners.h"
#include "matcher/default_weights.h"
#include "matcher/sceneglue_matcher.h"
#include "util/cpu_features.h"
#include "util/error.h"
#include "util/process_memory.h"

namespace sceneglue {
void RunBenchMatcher(const BenchMatcherOptions& o) {
  o.Check();
  SceneGlueMatcherOptions options;
  options.weights_path = ResolveWeights(o.weights, kDefaultSiftWeights);
  SG_CHECK(!options.weights_path.empty(), "bench matcher: no SceneGlue weights (use --weights)");
  options.precision = o.precision;
  options.num_threads = o.threads;
  options.engine = o.engine;
  options.prune_visibility = o.prune_visibility;
  options.prune_signal = o.prune_signal;
  const SceneGlueMatcher matcher(options);
  std::cout << "cpu: " << CpuModelName() << " (native bf16: " << (CpuSupportsBf16() ? "yes" : "no") << ")\n"
            << "threads: " << matcher.NumThreads() << " (" << matcher.ThreadSource() << ")\n";
  std::cout << std::fixed << std::setprecision(0);
  if (o.gemm_size > 0) {
    std::cout << "gemm " << o.gemm_size << "^3: bf16 " << MeasureGemmGflops(o.gemm_size, "bf16", 3) << " GFLOP/s, fp32 "
              << MeasureGemmGflops(o.gemm_size, "fp32", 3) << " GFLOP/s\n";
  }
  std::mt19937_64 rng(1);
  const ImageFeatures f0 = RandomImageFeatures(o.keypoints, 640, 480, matcher.DescriptorDim(), rng);
  const ImageFeatures f1 = RandomImageFeatures(o.keypoints, 640, 480, matcher.DescriptorDim(), rng);
  matcher.Match(f0, f1);  // warm-up: oneDNN kernel selection, allocator
  std::vector<double> ms;
  const int64_t faults_before = MinorPageFaults();
  for (int r = 0; r < o.repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    matcher.Match(f0, f1);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  const double faults_per_pair = static_cast<double>(MinorPageFaults() - faults_before) / o.repeats;
  std::sort(ms.begin(), ms.end());
  std::cout << std::setprecision(1) << "weights: " << options.weights_path << ", engine " << o.engine << ", precision "
            << matcher.ResolvedPrecision() << ", " << o.keypoints << " x " << o.keypoints << " keypoints\n"
            << "median " << ms[ms.size() / 2] << " ms per pair (" << o.repeats << " runs, min " << ms.front()
            << ", max " << ms.back() << ")\n"
            << "peak RSS " << PeakResidentMemoryBytes() / (1024.0 * 1024.0) << " MB\n"
            << "page faults per pair after warm-up: " << faults_per_pair
            << " (new pages touched; ~0: the forward reuses the memory of the warm-up)\n";
  std::cout.unsetf(std::ios::fixed);
}

}  // namespace sceneglue
