// `sceneglue sfm`: extract, pair, match, COLMAP database, verify, map.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterSfmCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sfm", "Structure-from-motion: extract, pair, match, COLMAP database, verify, map");
  auto o = std::make_shared<SfmOptions>();
  AddOptionTable(cmd, o, SfmOptionTable());
  cmd->callback([o] {
    PrintConfiguration("sfm", *o, SfmOptionTable());
    RunSfm(*o);
  });
}

}  // namespace sceneglue
