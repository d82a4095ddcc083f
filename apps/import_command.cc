// `sceneglue import`: features.h5 / matches.h5 into a COLMAP database.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterImportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("import", "Write features.h5 / matches.h5 into a COLMAP database (yours or new)");
  auto o = std::make_shared<ImportStepOptions>();
  AddOptionTable(cmd, o, ImportOptionTable());
  cmd->callback([o] {
    PrintConfiguration("import", *o, ImportOptionTable());
    RunImport(*o);
  });
}

}  // namespace sceneglue
