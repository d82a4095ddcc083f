// The CLI options several commands share, each declared once: its name, help,
// check and default. The choices come from pipelines/option_vocabulary.h.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "refine/keypoint_refiner.h"
#include <vector>

#include "pipelines/option_vocabulary.h"

namespace sceneglue {

// "a | b | c", for help texts.
std::string ChoicesText(const std::vector<std::string>& names);

struct MatchOptions;
struct SfmOptions;

// Inputs: must exist; the help says what the file is for the command.
CLI::Option* AddFeaturesFileOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddMatchesFileOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddPairsFileOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddImagesDirOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddImageListOption(CLI::App* cmd, std::string& path, const std::string& help);
// COLMAP model folders: the reference (localize, triangulate) and the ground truth (eval commands).
CLI::Option* AddReferenceModelOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddGtModelOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddGtStrechaOption(CLI::App* cmd, std::string& path, const std::string& help);
// --format bin | txt of a written COLMAP model.
CLI::Option* AddModelFormatOption(CLI::App* cmd, std::string& format);

CLI::Option* AddMatcherOption(CLI::App* cmd, std::string& matcher);
CLI::Option* AddWeightsOption(CLI::App* cmd, std::string& weights,
                              const std::string& help = "SceneGlue weights (default: the shipped SIFT model)");
CLI::Option* AddPrecisionOption(CLI::App* cmd, std::string& precision);
CLI::Option* AddMatchThresholdOption(CLI::App* cmd, double& threshold,
                                     const std::string& help = "SceneGlue match threshold (default: the weights' config)");
CLI::Option* AddRatioOption(CLI::App* cmd, double& ratio, const std::string& help);
CLI::Option* AddThreadsOption(CLI::App* cmd, int& threads, const std::string& help);
CLI::Option* AddMaxKeypointsOption(CLI::App* cmd, int& max_keypoints, int min, int max, const std::string& help);
// --sift-contrast-threshold: OpenCV SIFT's contrast threshold (-1: the extractor's default).
CLI::Option* AddSiftContrastThresholdOption(CLI::App* cmd, double& threshold);
// --resize-max: the extractor's long-side limit (-1: its default).
CLI::Option* AddResizeMaxOption(CLI::App* cmd, int& resize_max);
// --engine fast|reference: SceneGlue's inference engine.
CLI::Option* AddEngineOption(CLI::App* cmd, std::string& engine);
// --sampler narrow|broad: the training-pair sampler (train, eval homography).
CLI::Option* AddSamplerOption(CLI::App* cmd, std::string& sampler, const std::string& help);
// --threshold: the pixel distance under which a match counts as correct (eval homography, homography-dataset).
CLI::Option* AddCorrectMatchThresholdOption(CLI::App* cmd, double& threshold_px);
// --keypoint-budget: match only each image's strongest N keypoints (0: all).
CLI::Option* AddKeypointBudgetOption(CLI::App* cmd, size_t& budget);
// The refinement's --max-shift, --patch-size, --min-ncc, --max-track-size (refine, colmap-match --refine).
void AddKeypointRefinementOptions(CLI::App* cmd, KeypointRefinementOptions& refinement);
// --keypoint-selection strongest | candidates, --candidate-min-similarity, --candidate-nn-ratio.
void AddKeypointSelectionOptions(CLI::App* cmd, std::string& selection, double& min_similarity, double& nn_ratio);
CLI::Option* AddParallelPairsOption(CLI::App* cmd, int& parallel_pairs);
CLI::Option* AddPruneVisibilityOption(CLI::App* cmd, double& min_visibility);
CLI::Option* AddPruneSignalOption(CLI::App* cmd, std::string& signal);
CLI::Option* AddCameraModeOption(CLI::App* cmd, std::string& camera_mode);
CLI::Option* AddIntrinsicsOption(CLI::App* cmd, std::string& intrinsics, const std::string& help);
CLI::Option* AddColmapBinaryOption(CLI::App* cmd, std::string& colmap,
                                   const std::string& help = "COLMAP binary (default: colmap in PATH)");
CLI::Option* AddVerificationOption(CLI::App* cmd, std::string& verification,
                                   const std::vector<VerificationMethod>& allowed, const std::string& help);
CLI::Option* AddMapperOption(CLI::App* cmd, std::string& mapper);
CLI::Option* AddNumMatchedOption(CLI::App* cmd, int& num_matched, const std::string& help);
CLI::Option* AddLoopClosureOption(CLI::App* cmd, int& loop_closure, const std::string& help);
CLI::Option* AddWorkerOption(CLI::App* cmd, std::string& worker, const std::string& what);
CLI::Option* AddShardSizeOption(CLI::App* cmd, size_t& shard_size);

template <typename T>
CLI::Option* AddSeedOption(CLI::App* cmd, T& seed, const std::string& help) {
  return cmd->add_option("--seed", seed, help)->capture_default_str();
}

// Matcher, weights, precision, match threshold, nn ratio and threads of `match`-like commands.
void AddPairMatcherOptions(CLI::App* cmd, MatchOptions& match);

// Every `sfm` option except --images, --out and --pairs (shared by `sfm` and `batch`).
void AddSfmOptions(CLI::App* cmd, SfmOptions& sfm);

}  // namespace sceneglue
