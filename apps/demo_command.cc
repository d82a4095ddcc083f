// `sceneglue demo`: the main job end to end on an embedded synthetic scene:
// render views with known poses, then extract -> pairs -> match -> COLMAP
// database -> verification -> mapper, align the model to the GT and report
// camera errors.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/demo.h"

namespace sceneglue {

void RegisterDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo",
                                 "Full pipeline on an embedded synthetic scene: render, SfM with COLMAP, "
                                 "compare with the true cameras");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("--out", o->out, "Output folder (reruns resume)")->capture_default_str();
  cmd->add_option("--num-images", o->num_images, "Rendered views")->check(CLI::Range(3, 200))->capture_default_str();
  cmd->add_option("--num-queries", o->num_queries, "Held-out query views to localize")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  AddSeedOption(cmd, o->seed, "Scene seed");
  AddMatcherOption(cmd, o->matcher);
  AddMaxKeypointsOption(cmd, o->max_keypoints, 64, 16384, "SIFT keypoints per image");
  AddColmapBinaryOption(cmd, o->colmap);
  cmd->add_flag("!--no-report", o->report, "Do not write OUT/report.html at the end (sceneglue report)");
  cmd->callback([o] { RunDemo(*o); });
}

}  // namespace sceneglue
