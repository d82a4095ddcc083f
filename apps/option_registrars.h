// The CLI flags of the commands without a Python function (train, eval, bench,
// demo, viz, convert, localize-inloc), shared between them. The commands that
// are also Python functions declare theirs in pipelines/option_tables.h.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "pipelines/option_vocabulary.h"
#include "util/option_table.h"

namespace sceneglue {

// Inputs: must exist; the help says what the file is for the command.
CLI::Option* AddFeaturesFileOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddMatchesFileOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddPairsFileOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddImagesDirOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddGtModelOption(CLI::App* cmd, std::string& path, const std::string& help);
CLI::Option* AddGtStrechaOption(CLI::App* cmd, std::string& path, const std::string& help);
// --format bin | txt of a written COLMAP model.
CLI::Option* AddModelFormatOption(CLI::App* cmd, std::string& format);

CLI::Option* AddMatcherOption(CLI::App* cmd, std::string& matcher);
CLI::Option* AddWeightsOption(CLI::App* cmd, std::string& weights,
                              const std::string& help = "SceneGlue weights (default: the shipped SIFT model)");
CLI::Option* AddPrecisionOption(CLI::App* cmd, std::string& precision);
CLI::Option* AddMatchThresholdOption(
    CLI::App* cmd, double& threshold,
    const std::string& help = "SceneGlue match threshold (default: the weights' config)");
CLI::Option* AddRatioOption(CLI::App* cmd, double& ratio, const std::string& help);
CLI::Option* AddThreadsOption(CLI::App* cmd, int& threads, const std::string& help);
CLI::Option* AddMaxKeypointsOption(CLI::App* cmd, int& max_keypoints, int min, int max, const std::string& help);
// --engine fast|reference: SceneGlue's inference engine.
CLI::Option* AddEngineOption(CLI::App* cmd, std::string& engine);
// --sampler narrow|broad: the training-pair sampler (train, eval homography).
CLI::Option* AddSamplerOption(CLI::App* cmd, std::string& sampler, const std::string& help);
// --threshold: the pixel distance under which a match counts as correct (eval homography, homography-dataset).
CLI::Option* AddCorrectMatchThresholdOption(CLI::App* cmd, double& threshold_px);
CLI::Option* AddPruneVisibilityOption(CLI::App* cmd, double& min_visibility);
CLI::Option* AddPruneSignalOption(CLI::App* cmd, std::string& signal);
CLI::Option* AddIntrinsicsOption(CLI::App* cmd, std::string& intrinsics, const std::string& help);
CLI::Option* AddColmapBinaryOption(CLI::App* cmd, std::string& colmap,
                                   const std::string& help = "COLMAP binary (default: colmap in PATH)");

template <typename T>
CLI::Option* AddSeedOption(CLI::App* cmd, T& seed, const std::string& help) {
  return cmd->add_option("--seed", seed, help)->capture_default_str();
}

}  // namespace sceneglue
