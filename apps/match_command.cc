// `sceneglue match`: match the pairs of an HLoc pair file with SceneGlue or
// nearest neighbours into an HLoc-layout matches.h5, resumable and crash-safe.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterMatchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("match", "Match the image pairs of a pair file into matches.h5");
  auto o = std::make_shared<MatchOptions>();
  AddOptionTable(cmd, o, MatchOptionTable());
  cmd->callback([o] {
    PrintConfiguration("match", *o, MatchOptionTable());
    RunMatch(*o);
  });
}

}  // namespace sceneglue
