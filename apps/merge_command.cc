// `sceneglue merge`: the outputs of N cluster workers (`extract` / `match`
// with --worker K/N) as one features.h5 / matches.h5, checked against the
// image or pair list. The merged file links the workers' items (no data is
// copied; storage/worker_output.h), so merging again after a rerun costs only
// what is new, and a kill at any moment leaves the previous merged file.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterMergeCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("merge", "Merge the outputs of `extract` / `match` workers (--worker K/N) into one file");
  auto o = std::make_shared<MergeOptions>();
  AddOptionTable(cmd, o, MergeOptionTable());
  cmd->callback([o] {
    PrintConfiguration("merge", *o, MergeOptionTable());
    RunMerge(*o);
  });
}

}  // namespace sceneglue
