// `sceneglue import`: features.h5 / matches.h5 into a COLMAP database.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/import.h"

namespace sceneglue {

void RegisterImportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("import", "Write features.h5 / matches.h5 into a COLMAP database (yours or new)");
  auto o = std::make_shared<ImportStepOptions>();
  cmd->add_option("--database", o->database, "COLMAP database (created if absent)")->required();
  cmd->add_option("--colmap-version", o->colmap_version,
                  "Layout of a new database: 3.8 | 3.9 | 3.10 | 3.11 | 3.12 | 3.13 | 4 (default: the installed colmap's)")
      ->check(CLI::IsMember({"3.8", "3.9", "3.10", "3.11", "3.12", "3.13", "4", "4.0", "4.1"}));
  AddColmapBinaryOption(cmd, o->colmap, "COLMAP binary whose version picks the default layout (default: PATH)");
  AddFeaturesFileOption(cmd, o->features, "features.h5")->required();
  AddMatchesFileOption(cmd, o->matches, "matches.h5")->required();
  AddPairsFileOption(cmd, o->pairs, "Only these pairs (default: every pair the matches file holds)");
  AddCameraModeOption(cmd, o->camera_mode);
  AddIntrinsicsOption(cmd, o->intrinsics, "Known intrinsics list");
  cmd->add_option("--min-match-score", o->min_match_score, "Drop matches scoring below this")->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--skip-geometric-verification", o->skip_verification, "Also write the matches as verified inliers");
  cmd->add_flag("--overwrite", o->overwrite, "Replace differing matches of a pair instead of failing");
  cmd->add_flag("--only-new", o->only_new,
                "Skip images that have keypoints and pairs that have matches in the database, unread (fast reruns)");
  cmd->callback([o] { RunImport(*o); });
}

}  // namespace sceneglue
