// `sceneglue colmap-match`: the drop-in replacement of `colmap
// exhaustive_matcher` / `sequential_matcher` / `matches_importer`: matches the
// SIFT features COLMAP already extracted into its database with SceneGlue (or
// nn), then verifies them so `colmap mapper` can run right after. Option
// names follow COLMAP's spelling.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterColmapMatchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("colmap-match",
                                 "Match the SIFT features in a COLMAP database with SceneGlue (drop-in for "
                                 "colmap exhaustive_matcher / sequential_matcher / matches_importer)");
  auto o = std::make_shared<ColmapMatchOptions>();
  AddOptionTable(cmd, o, ColmapMatchOptionTable());
  cmd->callback([o] {
    PrintConfiguration("colmap-match", *o, ColmapMatchOptionTable());
    RunColmapMatch(*o);
  });
}

}  // namespace sceneglue
