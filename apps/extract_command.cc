// `sceneglue extract`: local features of every image of a folder tree (or an
// image list) into an HLoc-layout features.h5, resumable and crash-safe.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterExtractCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("extract", "Extract local features of a folder of images into features.h5");
  auto o = std::make_shared<ExtractOptions>();
  AddOptionTable(cmd, o, ExtractOptionTable());
  cmd->callback([o] {
    PrintConfiguration("extract", *o, ExtractOptionTable());
    RunExtract(*o);
  });
}

}  // namespace sceneglue
