// `sceneglue triangulate`: 3D points for a reference model whose poses and
// intrinsics are known (HLoc's triangulation): a database with the model's
// camera and image ids, our keypoints and matches, verification against the
// known poses, then `colmap point_triangulator` with everything fixed.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterTriangulateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("triangulate", "Triangulate 3D points for a reference model with known poses");
  auto o = std::make_shared<TriangulateOptions>();
  AddOptionTable(cmd, o, TriangulateOptionTable());
  cmd->callback([o] {
    PrintConfiguration("triangulate", *o, TriangulateOptionTable());
    RunTriangulate(*o);
  });
}

}  // namespace sceneglue
