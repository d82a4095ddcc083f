// The option groups of several commands: a pair matcher's options (match,
// colmap-match) and sfm's (sfm, batch).
#include "apps/option_registrars.h"
#include "pipelines/match.h"
#include "pipelines/sfm.h"

namespace sceneglue {
void AddPairMatcherOptions(CLI::App* cmd, MatchOptions& match) {
  AddMatcherOption(cmd, match.matcher);
  AddWeightsOption(cmd, match.weights);
  AddPrecisionOption(cmd, match.precision);
  AddMatchThresholdOption(cmd, match.match_threshold);
  AddRatioOption(cmd, match.ratio, "nn: Lowe ratio (0: off; HLoc NN-ratio: 0.8)");
  AddThreadsOption(cmd, match.threads,
                   "SceneGlue threads (0: OMP_NUM_THREADS, else SLURM_CPUS_PER_TASK, else the CPUs this process may use)");
  AddEngineOption(cmd, match.engine);
  AddKeypointBudgetOption(cmd, match.keypoint_budget);
  AddKeypointSelectionOptions(cmd, match.keypoint_selection, match.candidate_min_similarity, match.candidate_nn_ratio);
  AddParallelPairsOption(cmd, match.parallel_pairs);
  AddPruneVisibilityOption(cmd, match.prune_visibility);
  AddPruneSignalOption(cmd, match.prune_signal);
}

void AddSfmOptions(CLI::App* cmd, SfmOptions& o) {
  cmd->add_option("--pairs-from", o.pairs_from, ChoicesText(PairMethodNames(ImagePairMethods())) + " (VLAD over the SIFT)")
      ->check(CLI::IsMember(PairMethodNames(ImagePairMethods())))
      ->capture_default_str();
  AddLoopClosureOption(cmd, o.loop_closure, "sequential: add each image's top-k VLAD neighbours (0: off)");
  AddNumMatchedOption(cmd, o.num_matched, "sequential: images after each image; retrieval: top-k");
  cmd->add_option("--conf", o.conf, "Extractor")->check(CLI::IsMember({"sift"}))->capture_default_str();
  AddMaxKeypointsOption(cmd, o.max_keypoints, 16, 1 << 16, "Keypoints per image");
  AddSiftContrastThresholdOption(cmd, o.sift_contrast_threshold);
  AddResizeMaxOption(cmd, o.resize_max);
  AddMatcherOption(cmd, o.matcher);
  AddWeightsOption(cmd, o.weights);
  AddPrecisionOption(cmd, o.precision);
  AddKeypointBudgetOption(cmd, o.keypoint_budget);
  AddKeypointSelectionOptions(cmd, o.keypoint_selection, o.candidate_min_similarity, o.candidate_nn_ratio);
  AddParallelPairsOption(cmd, o.parallel_pairs);
  AddCameraModeOption(cmd, o.camera_mode);
  AddIntrinsicsOption(cmd, o.intrinsics, "Known intrinsics: 'name MODEL W H params...' per line");
  cmd->add_flag("--fixed-intrinsics{false}", o.refine_intrinsics, "Keep focal length and distortion fixed in bundle adjustment");
  AddVerificationOption(cmd, o.verification,
                        {VerificationMethod::kColmap, VerificationMethod::kOurs, VerificationMethod::kNone},
                        "colmap (matches_importer) | ours (OpenCV USAC) | none");
  AddMapperOption(cmd, o.mapper);
  cmd->add_flag("!--no-report", o.report, "Do not write WS/report.html at the end (sceneglue report)");
  cmd->add_flag("--refine,!--no-refine", o.refine,
                "Refine the matched keypoints across tracks before mapping (sceneglue refine; default on, "
                "--no-refine maps the keypoints as extracted)");
  cmd->add_option("--refined-max-error", o.refined_max_error,
                  "--refine: verify the matches again on the refined keypoints at this max error, pixels (0: keep "
                  "the first verification's inliers)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  AddKeypointRefinementOptions(cmd, o.refinement);
  cmd->add_option("--import-batch-size", o.import_batch_size, "Database rows per transaction")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  AddColmapBinaryOption(cmd, o.colmap);
  cmd->add_flag("--verbose-colmap", o.echo_colmap, "Copy COLMAP's log to stderr (it is always in WS/colmap.log)");
}

}  // namespace sceneglue
