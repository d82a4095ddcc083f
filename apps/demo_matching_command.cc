// `sceneglue demo`: two views of a procedurally generated textured scene
// related by a known homography; extract SIFT, match, and count how many
// matches are correct against the known H.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/demo_matching.h"

namespace sceneglue {

void RegisterMatchingDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo-matching",
                                 "Match two synthetic views related by a known homography and score the matches");
  auto options = std::make_shared<DemoMatchingOptions>();
  AddSeedOption(cmd, options->seed, "Scene and homography seed");
  AddMaxKeypointsOption(cmd, options->max_keypoints, 1, 1 << 20, "SIFT keypoints per image");
  AddWeightsOption(cmd, options->weights, "SceneGlue weights for SIFT (default: the shipped model if present)");
  AddPrecisionOption(cmd, options->precision);
  AddRatioOption(cmd, options->ratio, "Lowe ratio of the nn baseline");
  cmd->add_option("--save", options->save_dir, "Folder to write the two views and a match image into");
  cmd->callback([options] { RunDemoMatching(*options); });
}

}  // namespace sceneglue
