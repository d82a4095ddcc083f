// `sceneglue bench matcher`: the time of one SceneGlue pair on this machine,
// with what it depends on printed beside it (CPU, threads, the measured GEMM
// rate, peak memory), so a number can be compared with one from elsewhere.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/bench_matcher.h"

namespace sceneglue {

void RegisterBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Measure the matcher on this machine (docs/BENCHMARKS.md)");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("matcher", "Median time of one SceneGlue pair on random keypoints");
  auto o = std::make_shared<BenchMatcherOptions>();
  AddWeightsOption(cmd, o->weights);
  cmd->add_option("--keypoints", o->keypoints, "Keypoints per image")->capture_default_str();
  AddPrecisionOption(cmd, o->precision);
  AddEngineOption(cmd, o->engine);
  AddPruneVisibilityOption(cmd, o->prune_visibility);
  AddPruneSignalOption(cmd, o->prune_signal);
  AddThreadsOption(cmd, o->threads, "Intra-op threads (0: OMP_NUM_THREADS, Slurm, affinity)");
  cmd->add_option("--repeats", o->repeats, "Timed pairs after one warm-up")->capture_default_str();
  cmd->add_option("--gemm-size", o->gemm_size, "Also measure the n^3 GEMM rate (0: skip)")->capture_default_str();
  cmd->callback([o] { RunBenchMatcher(*o); });
}

}  // namespace sceneglue
