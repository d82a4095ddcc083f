// `sceneglue refine`: keypoints refined across the tracks of their matches.
#include <iomanip>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/refine.h"
#include "util/progress.h"

namespace sceneglue {

void RegisterRefineCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("refine", "Refine matched keypoints across tracks (sub-pixel, appearance only)");
  auto o = std::make_shared<RefineOptions>();
  AddFeaturesFileOption(cmd, o->features, "features.h5 (HLoc layout)")->required();
  auto* matches = AddMatchesFileOption(cmd, o->matches, "matches.h5 (raw or verified)");
  cmd->add_option("--database", o->database,
                  "Instead of --matches: a COLMAP database of these features whose verified inlier matches form the "
                  "tracks; the refined keypoints are written into it too (the extracted ones kept, as colmap-match "
                  "--restore_keypoints restores them)")
      ->check(CLI::ExistingFile)
      ->excludes(matches);
  AddPairsFileOption(cmd, o->pairs, "Pairs to read (default: every image pair the matches file holds)");
  AddImagesDirOption(cmd, o->images, "Image root")->required();
  cmd->add_option("--out", o->out, "Refined features.h5 (keypoints replaced, the rest copied)")->required();
  AddKeypointRefinementOptions(cmd, o->refinement);
  cmd->add_option("--min-match-score", o->min_match_score, "Matches scoring below this join no track")
      ->capture_default_str();
  AddThreadsOption(cmd, o->refinement.threads, "Threads (0: all cores)");
  cmd->callback([o] {
    const RefineSummary s = RunRefine(*o);
    const KeypointRefinementStats& r = s.refinement;
    std::cout << std::fixed << std::setprecision(3) << "refined " << s.num_images << " images over " << s.num_pairs
              << " pairs: " << s.tracks.num_tracks << " tracks (" << s.tracks.num_inconsistent_tracks
              << " inconsistent components"
              << (s.tracks.num_split_tracks ? " split into " + std::to_string(s.tracks.num_split_tracks) + " tracks, " +
                                                  std::to_string(s.tracks.num_cut_matches) + " matches cut"
                                            : std::string(" dropped"))
              << "), " << r.num_moved << " of " << r.num_observations << " observations moved ("
              << r.num_rejected << " rejected, " << r.num_skipped << " skipped); shift median " << r.median_shift_px
              << " px, mean " << r.mean_shift_px << ", p95 " << r.p95_shift_px << ", max " << r.max_shift_px << " in "
              << FormatDuration(s.seconds) << "\n";
  });
}

}  // namespace sceneglue
