// `sceneglue localize-inloc` (HLoc's localize_inloc): no SfM model; the 3D
// point of each matched database keypoint comes from the cutout's XYZcut
// scan, moved to the global frame with the scan's P_after_GICP; all
// retrieved cutouts with enough matches are pooled into one P3P LO-RANSAC.
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterLocalizeInlocCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("localize-inloc", "Localize InLoc queries against database cutouts with 3D scans");
  auto o = std::make_shared<LocalizeInlocOptions>();
  AddOptionTable(cmd, o, LocalizeInlocOptionTable());
  cmd->callback([o] { RunLocalizeInloc(*o); });
}

}  // namespace sceneglue
