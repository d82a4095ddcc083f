// `sceneglue bench matcher`: the time of one SceneGlue pair on this machine,
// with what it depends on printed beside it (CPU, threads, the measured GEMM
// rate, peak memory), so a number can be compared with one from elsewhere.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/bench_matcher.h"
#include "pipelines/bench_refine.h"
#include "util/cpu_features.h"

#include <iostream>

namespace sceneglue {

void RegisterBenchCommand(CLI::App& app) {
  auto* bench =
      app.add_subcommand("bench", "Measure the matcher or the refinement on this machine (docs/BENCHMARKS.md)");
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

  auto* refine = bench->add_subcommand(
      "refine", "Keypoint refinement's time per image and memory on a synthetic sequence of --images images");
  auto r = std::make_shared<BenchRefineOptions>();
  refine->add_option("--images", r->images, "Images in the sequence")->capture_default_str();
  refine->add_option("--points-per-image", r->points_per_image, "World points whose track starts in each image")
      ->capture_default_str();
  refine->add_option("--track-length", r->track_length, "Consecutive images that see each point")
      ->capture_default_str();
  refine->add_option("--perturbation", r->perturbation_px, "Keypoint noise of the non-anchor observations, px")
      ->capture_default_str();
  AddThreadsOption(refine, r->threads, "Threads (0: all cores)");
  refine->callback([r] {
    const BenchRefineSummary s = RunBenchRefine(*r);
    std::cout << "cpu: " << CpuModelName() << "\n"
              << "images " << s.num_images << ", tracks " << s.num_tracks << ", observations " << s.num_observations
              << "\n"
              << "refine " << s.seconds << " s, " << 1000.0 * s.seconds / s.num_images << " ms per image (rendering "
              << s.render_seconds << " s, not counted)\n"
              << "median error of the perturbed observations " << s.median_error_before_px << " px -> "
              << s.median_error_after_px << " px; " << s.refinement.num_moved << " of " << s.refinement.num_observations
              << " moved\n"
              << "peak RSS " << s.peak_rss_mb << " MB, image windows held at once " << s.refinement.peak_window_mb
              << " MB\n";
  });
}

}  // namespace sceneglue
