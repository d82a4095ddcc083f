// The shared CLI options of matchers and of match evaluation (declared in
// apps/option_registrars.h with the others; split from option_registrars.cc
// to keep files small).
#include "apps/option_registrars.h"

#include "matcher/inference_engine.h"
#include "matcher/visibility_pruning.h"
#include "pipelines/match.h"
#include "training/training_pairs.h"

namespace sceneglue {
namespace {

constexpr int kMaxThreads = 1024;

}  // namespace

CLI::Option* AddMatcherOption(CLI::App* cmd, std::string& matcher) {
  return cmd->add_option("--matcher", matcher, ChoicesText(MatcherKindNames()))
      ->check(CLI::IsMember(MatcherKindNames()))
      ->capture_default_str();
}

CLI::Option* AddWeightsOption(CLI::App* cmd, std::string& weights, const std::string& help) {
  return cmd->add_option("--weights", weights, help);
}

CLI::Option* AddPrecisionOption(CLI::App* cmd, std::string& precision) {
  return cmd->add_option("--precision", precision, "SceneGlue precision: " + ChoicesText(PrecisionChoiceNames()))
      ->check(CLI::IsMember(PrecisionChoiceNames()))
      ->capture_default_str();
}

CLI::Option* AddMatchThresholdOption(CLI::App* cmd, double& threshold, const std::string& help) {
  return cmd->add_option("--match-threshold", threshold, help)->check(CLI::Range(0.0, 1.0));
}

CLI::Option* AddRatioOption(CLI::App* cmd, double& ratio, const std::string& help) {
  return cmd->add_option("--ratio", ratio, help)->check(CLI::Range(0.0, 1.0))->capture_default_str();
}

CLI::Option* AddThreadsOption(CLI::App* cmd, int& threads, const std::string& help) {
  return cmd->add_option("--threads", threads, help)->check(CLI::Range(0, kMaxThreads))->capture_default_str();
}

CLI::Option* AddSamplerOption(CLI::App* cmd, std::string& sampler, const std::string& help) {
  return cmd->add_option("--sampler", sampler, help)->check(CLI::IsMember(TrainingPairPresetNames()))->capture_default_str();
}

CLI::Option* AddCorrectMatchThresholdOption(CLI::App* cmd, double& threshold_px) {
  return cmd->add_option("--threshold", threshold_px, "Correct-match threshold, pixels")->capture_default_str();
}

CLI::Option* AddEngineOption(CLI::App* cmd, std::string& engine) {
  return cmd
      ->add_option("--engine", engine,
                   "SceneGlue inference: fast (fused attention and Sinkhorn) | reference (libtorch throughout)")
      ->check(CLI::IsMember(InferenceEngineNames()))
      ->capture_default_str();
}

CLI::Option* AddParallelPairsOption(CLI::App* cmd, int& parallel_pairs) {
  return cmd
      ->add_option("--parallel-pairs", parallel_pairs,
                   "Pairs matched at once, sharing --threads (for many cores, where one pair scales worse; no "
                   "faster on 2 cores, docs/BENCHMARKS.md)")
      ->check(CLI::Range(1, kMaxParallelPairs))
      ->capture_default_str();
}

CLI::Option* AddKeypointBudgetOption(CLI::App* cmd, size_t& budget) {
  return cmd
      ->add_option("--keypoint-budget", budget,
                   "Match only each image's strongest N keypoints (by score, then scale; 0: all). Matching time "
                   "grows with N^2: trade completeness for time")
      ->check(CLI::Range(0, 1 << 20))
      ->capture_default_str();
}

void AddKeypointRefinementOptions(CLI::App* cmd, KeypointRefinementOptions& refinement) {
  cmd->add_option("--max-shift", refinement.max_shift_px, "Refinement: largest move of a keypoint per coordinate, pixels")
      ->capture_default_str();
  cmd->add_option("--patch-size", refinement.patch_size, "Refinement: patch samples per side (odd)")->capture_default_str();
  cmd->add_option("--patch-scale", refinement.patch_scale,
                  "Refinement: patch side over the keypoint's diameter (its sample spacing clamped to 0.5-3 px)")
      ->capture_default_str();
  cmd->add_option("--consistent-scale", refinement.consistent_scale,
                  "Refinement: a track's patches cover the same surface (spacing and blur scaled by each keypoint's "
                  "size over the anchor's); false: each keypoint's own spacing, one blur")
      ->capture_default_str();
  cmd->add_option("--max-sample-spacing", refinement.max_sample_spacing_px,
                  "Refinement: largest spacing of a patch's samples, pixels")
      ->capture_default_str();
  cmd->add_option("--smoothing-sigma", refinement.smoothing_sigma,
                  "Refinement: blur of the images in the fine pass, pixels")
      ->capture_default_str();
  cmd->add_option("--coarse-smoothing-sigma", refinement.coarse_smoothing_sigma,
                  "Refinement: blur of the images in the coarse pass, pixels (0: no coarse pass)")
      ->capture_default_str();
  cmd->add_option("--max-deformation", refinement.max_deformation,
                  "Refinement: bound of each entry of a patch's affine deformation (foreshortening between views)")
      ->capture_default_str();
  cmd->add_option("--coarse-patch-size", refinement.coarse_patch_size,
                  "Refinement: samples per side of the coarse pass's patch, over the same area (0: --patch-size)")
      ->capture_default_str();
  cmd->add_option("--max-photometric-change", refinement.max_photometric_change,
                  "Refinement: bound of a patch's solved gain and bias on its normalised intensities (0: none)")
      ->capture_default_str();
  cmd->add_option("--window-sigma", refinement.window_sigma,
                  "Refinement: Gaussian weight over the patch, sigma in patch half-widths (0: uniform)")
      ->capture_default_str();
  cmd->add_option("--min-ncc", refinement.min_ncc, "Refinement: keep a shift only at this NCC with the anchor or more")
      ->capture_default_str();
  cmd->add_option("--split-inconsistent-tracks", refinement.split_inconsistent_tracks,
                  "Refinement: split components with two keypoints of one image into consistent tracks (false: drop them)")
      ->capture_default_str();
  cmd->add_option("--max-track-size", refinement.max_track_size, "Refinement: larger tracks are split")
      ->capture_default_str();
}

void AddKeypointSelectionOptions(CLI::App* cmd, std::string& selection, double& min_similarity, double& nn_ratio) {
  cmd->add_option("--keypoint-selection", selection,
                  "Which keypoints --keypoint-budget keeps: strongest (each image's own) | candidates (SceneGlue, per "
                  "pair: the best descriptor similarity to the other image, one cheap GEMM per pair; nn ignores it)")
      ->check(CLI::IsMember({"strongest", "candidates"}))
      ->capture_default_str();
  cmd->add_option("--candidate-min-similarity", min_similarity,
                  "candidates: also leave out keypoints whose best similarity to the other image is below this "
                  "(0: off), so pairs that overlap little cost less")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--candidate-nn-ratio", nn_ratio,
                  "candidates: match the keypoints the budget leaves out by mutual nearest neighbour with this Lowe "
                  "ratio, from the same GEMM (0: they stay unmatched)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
}

CLI::Option* AddPruneVisibilityOption(CLI::App* cmd, double& min_visibility) {
  return cmd
      ->add_option("--prune-visibility", min_visibility,
                   "SceneGlue: after half the layers, drop keypoints whose --prune-signal is below this from the rest "
                   "(they come back unmatched; 0: off; assignment: 0.003-0.01, docs/BENCHMARKS.md)")
      ->check(CLI::Range(0.0, 0.999))
      ->capture_default_str();
}

CLI::Option* AddPruneSignalOption(CLI::App* cmd, std::string& signal) {
  return cmd
      ->add_option("--prune-signal", signal,
                   "What --prune-visibility thresholds: assignment (the dual softmax of the intermediate features' "
                   "similarities) | visibility (the visibility decoder on them)")
      ->check(CLI::IsMember(PruningSignalNames()))
      ->capture_default_str();
}

CLI::Option* AddMaxKeypointsOption(CLI::App* cmd, int& max_keypoints, int min, int max, const std::string& help) {
  return cmd->add_option("--max-keypoints", max_keypoints, help)->check(CLI::Range(min, max))->capture_default_str();
}

CLI::Option* AddResizeMaxOption(CLI::App* cmd, int& resize_max) {
  return cmd->add_option("--resize-max", resize_max, "Long-side limit in pixels (0: none; default: sift 1600, superpoint_ms 1024)")
      ->check(CLI::Range(-1, 1 << 16));
}

CLI::Option* AddSiftContrastThresholdOption(CLI::App* cmd, double& threshold) {
  return cmd
      ->add_option("--sift-contrast-threshold", threshold,
                   "SIFT detection threshold, OpenCV's contrastThreshold (-1: 0.04, OpenCV's and Lowe's; 0.02 is "
                   "COLMAP's peak_threshold 0.02 / 3 octave layers: more keypoints in low-contrast images)")
      ->check(CLI::Number)
      ->capture_default_str();
}

}  // namespace sceneglue
