// `sceneglue refine`: keypoints refined across the tracks of their matches.
#include <iomanip>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"
#include "util/progress.h"

namespace sceneglue {

void RegisterRefineCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("refine", "Refine matched keypoints across tracks (sub-pixel, appearance only)");
  auto o = std::make_shared<RefineOptions>();
  AddOptionTable(cmd, o, RefineOptionTable());
  cmd->callback([o] {
    PrintConfiguration("refine", *o, RefineOptionTable());
    const RefineSummary s = RunRefine(*o);
    const KeypointRefinementStats& r = s.refinement;
    std::cout << std::fixed << std::setprecision(3) << "refined " << s.num_images << " images over " << s.num_pairs
              << " pairs: " << s.tracks.num_tracks << " tracks (" << s.tracks.num_inconsistent_tracks
              << " inconsistent components"
              << (s.tracks.num_split_tracks ? " split into " + std::to_string(s.tracks.num_split_tracks) + " tracks, " +
                                                  std::to_string(s.tracks.num_cut_matches) + " matches cut"
                                            : std::string(" dropped"))
              << "), " << r.num_moved << " of " << r.num_observations << " observations moved (" << r.num_rejected
              << " rejected, " << r.num_skipped << " skipped); shift median " << r.median_shift_px << " px, mean "
              << r.mean_shift_px << ", p95 " << r.p95_shift_px << ", max " << r.max_shift_px << " in "
              << FormatDuration(s.seconds) << "\n";
  });
}

}  // namespace sceneglue
