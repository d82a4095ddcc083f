// `sceneglue pairs`: write an HLoc pair file.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterPairsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "pairs", "Write an HLoc pair file: exhaustive, sequential, retrieval (VLAD), covisibility or poses");
  auto o = std::make_shared<PairsOptions>();
  AddOptionTable(cmd, o, PairsOptionTable());
  cmd->callback([o] {
    PrintConfiguration("pairs", *o, PairsOptionTable());
    RunPairs(*o);
  });
}

}  // namespace sceneglue
