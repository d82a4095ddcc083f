// `sceneglue demo`: the main job end to end on an embedded synthetic scene:
// render views with known poses, then extract -> pairs -> match -> COLMAP
// database -> verification -> mapper, align the model to the GT and report
// camera errors.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo",
                                 "Full pipeline on an embedded synthetic scene: render, SfM with COLMAP, "
                                 "compare with the true cameras");
  auto o = std::make_shared<DemoOptions>();
  AddOptionTable(cmd, o, DemoOptionTable());
  cmd->callback([o] {
    PrintConfiguration("demo", *o, DemoOptionTable());
    RunDemo(*o);
  });
}

}  // namespace sceneglue
