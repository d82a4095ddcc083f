// `sceneglue localize-inloc` (HLoc's localize_inloc): no SfM model; the 3D
// point of each matched database keypoint comes from the cutout's XYZcut
// scan, moved to the global frame with the scan's P_after_GICP; all
// retrieved cutouts with enough matches are pooled into one P3P LO-RANSAC.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/localize_inloc.h"

namespace sceneglue {

void RegisterLocalizeInlocCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("localize-inloc", "Localize InLoc queries against database cutouts with 3D scans");
  auto o = std::make_shared<LocalizeInlocOptions>();
  cmd->add_option("--dataset", o->dataset, "InLoc root (database/cutouts, database/alignments, query)")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddPairsFileOption(cmd, o->pairs, "Retrieval pairs: 'query cutout' per line")->required();
  AddFeaturesFileOption(cmd, o->features, "features.h5 of queries and cutouts")->required();
  AddMatchesFileOption(cmd, o->matches, "matches.h5 of the pairs")->required();
  cmd->add_option("--out", o->out, "Poses file")->required();
  cmd->add_option("--threshold", o->threshold, "RANSAC threshold, pixels (full-resolution queries)")->capture_default_str();
  cmd->add_option("--skip-matches", o->skip_matches, "Ignore cutouts with fewer matches")->capture_default_str();
  cmd->add_option("--query-focal", o->query_focal, "Query focal length in pixels (default: 4032 * 28 / 36)")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  cmd->add_flag("--full-names", o->full_names, "Write full query names instead of basenames");
  cmd->callback([o] { RunLocalizeInloc(*o); });
}

}  // namespace sceneglue
