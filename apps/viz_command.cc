// `sceneglue viz matches`: the two images side by side with match lines
// coloured by confidence, optionally each keypoint's visibility probability
// as a heat colour (the paper's visualization).
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/viz.h"

namespace sceneglue {

void RegisterVizCommand(CLI::App& app) {
  auto* viz = app.add_subcommand("viz", "Visualize features and matches");
  viz->require_subcommand(1);
  auto* cmd = viz->add_subcommand("matches", "Draw one pair's matches (colour = confidence)");
  auto o = std::make_shared<VizOptions>();
  AddImagesDirOption(cmd, o->images, "Image root folder")->required();
  AddFeaturesFileOption(cmd, o->features, "features.h5")->required();
  AddMatchesFileOption(cmd, o->matches, "matches.h5")->required();
  cmd->add_option("--pair", o->pair, "\"name0 name1\"")->required();
  cmd->add_flag("--visibility", o->visibility, "Colour keypoints by SceneGlue's visibility probability");
  cmd->add_option("--out", o->out, "Output image (png/jpg)")->required();
  cmd->callback([o] { RunViz(*o); });
}

}  // namespace sceneglue
