// `sceneglue bench matcher`: the time of one SceneGlue pair on this machine,
// with what it depends on printed beside it (CPU, threads, the measured GEMM
// rate, peak memory), so a number can be compared with one from elsewhere.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <random>
#include <vector>

#include "apps/commands.h"
#include "features/random_features.h"
#include "matcher/benchmark_runners.h"
#include "matcher/default_weights.h"
#include "matcher/sceneglue_matcher.h"
#include "util/cpu_features.h"
#include "util/error.h"
#include "util/process_memory.h"

namespace sceneglue {
namespace {

struct BenchMatcherOptions {
  std::string weights;
  int keypoints = 2048;
  std::string precision = "auto";
  std::string engine = "reference";
  int threads = 0;
  int repeats = 5;
  int gemm_size = 2048;

  void Check() const {
    SG_CHECK(keypoints > 0 && repeats > 0 && gemm_size >= 0, "bench matcher: --keypoints and --repeats must be > 0");
    SG_CHECK(engine == "reference", "bench matcher: --engine ", engine,
             " is not built yet (issue #15); the libtorch reference engine is the only one");
  }
};

void RunBenchMatcher(const BenchMatcherOptions& o) {
  o.Check();
  SceneGlueMatcherOptions options;
  options.weights_path = ResolveWeights(o.weights, kDefaultSiftWeights);
  SG_CHECK(!options.weights_path.empty(), "bench matcher: no SceneGlue weights (use --weights)");
  options.precision = o.precision;
  options.num_threads = o.threads;
  const SceneGlueMatcher matcher(options);
  std::cout << "cpu: " << CpuModelName() << " (native bf16: " << (CpuSupportsBf16() ? "yes" : "no") << ")\n"
            << "threads: " << matcher.NumThreads() << " (" << matcher.ThreadSource() << ")\n";
  std::cout << std::fixed << std::setprecision(0);
  if (o.gemm_size > 0) {
    std::cout << "gemm " << o.gemm_size << "^3: bf16 " << MeasureGemmGflops(o.gemm_size, "bf16", 3)
              << " GFLOP/s, fp32 " << MeasureGemmGflops(o.gemm_size, "fp32", 3) << " GFLOP/s\n";
  }
  std::mt19937_64 rng(1);
  const ImageFeatures f0 = RandomImageFeatures(o.keypoints, 640, 480, matcher.DescriptorDim(), rng);
  const ImageFeatures f1 = RandomImageFeatures(o.keypoints, 640, 480, matcher.DescriptorDim(), rng);
  matcher.Match(f0, f1);  // warm-up: oneDNN kernel selection, allocator
  std::vector<double> ms;
  for (int r = 0; r < o.repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    matcher.Match(f0, f1);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  std::cout << std::setprecision(1) << "weights: " << options.weights_path << ", engine " << o.engine
            << ", precision " << matcher.ResolvedPrecision() << ", " << o.keypoints << " x " << o.keypoints
            << " keypoints\n"
            << "median " << ms[ms.size() / 2] << " ms per pair (" << o.repeats << " runs, min " << ms.front()
            << ", max " << ms.back() << ")\n"
            << "peak RSS " << PeakResidentMemoryBytes() / (1024.0 * 1024.0) << " MB\n";
  std::cout.unsetf(std::ios::fixed);
}

}  // namespace

void RegisterBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Measure the matcher on this machine (docs/BENCHMARKS.md)");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("matcher", "Median time of one SceneGlue pair on random keypoints");
  auto o = std::make_shared<BenchMatcherOptions>();
  cmd->add_option("--weights", o->weights, "SceneGlue weights (default: the shipped SIFT model)");
  cmd->add_option("--keypoints", o->keypoints, "Keypoints per image")->capture_default_str();
  cmd->add_option("--precision", o->precision, "auto | fp32 | bf16")
      ->check(CLI::IsMember({"auto", "fp32", "bf16"}))
      ->capture_default_str();
  cmd->add_option("--engine", o->engine, "reference (libtorch); fast: not built yet")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Intra-op threads (0: OMP_NUM_THREADS, Slurm, affinity)")
      ->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed pairs after one warm-up")->capture_default_str();
  cmd->add_option("--gemm-size", o->gemm_size, "Also measure the n^3 GEMM rate (0: skip)")->capture_default_str();
  cmd->callback([o] { RunBenchMatcher(*o); });
}

}  // namespace sceneglue
