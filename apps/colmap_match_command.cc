// `sceneglue colmap-match`: the drop-in replacement of `colmap
// exhaustive_matcher` / `sequential_matcher` / `matches_importer`: matches the
// SIFT features COLMAP already extracted into its database with SceneGlue (or
// nn), then verifies them so `colmap mapper` can run right after. Option
// names follow COLMAP's spelling.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/colmap_match.h"

namespace sceneglue {

void RegisterColmapMatchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("colmap-match",
                                 "Match the SIFT features in a COLMAP database with SceneGlue (drop-in for "
                                 "colmap exhaustive_matcher / sequential_matcher / matches_importer)");
  auto o = std::make_shared<ColmapMatchOptions>();
  cmd->add_option("--database_path", o->database_path, "COLMAP database with keypoints and descriptors")->required();
  cmd->add_flag("--exhaustive", o->exhaustive, "Match every pair of images");
  cmd->add_flag("--sequential", o->sequential, "Match each image with the next --overlap images (by name)");
  cmd->add_option("--overlap", o->overlap, "sequential: images after each image")->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_flag("--quadratic_overlap", o->quadratic_overlap, "sequential: also match i with i + 2^k");
  cmd->add_option("--match_list", o->match_list, "Pairs to match: 'name1 name2' per line")->check(CLI::ExistingFile);
  AddPairMatcherOptions(cmd, o->match);
  AddVerificationOption(cmd, o->verification,
                        {VerificationMethod::kAuto, VerificationMethod::kColmap, VerificationMethod::kOurs},
                        "auto (colmap for 3.8 databases, ours for newer layouts) | colmap (matches_importer) | ours (OpenCV USAC)");
  AddColmapBinaryOption(cmd, o->colmap);
  cmd->add_flag("--overwrite", o->overwrite, "Re-match pairs that already have matches");
  cmd->add_option("--batch_size", o->batch_size, "Pairs per database transaction (a kill loses at most this many)")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--keypoint_score", o->keypoint_score, "Detection score given to COLMAP keypoints (COLMAP stores none)")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  AddWorkerOption(cmd, o->worker, "match this share into DATABASE.matches.wKofN.h5 (the database is only read)");
  cmd->add_option("--merge_workers", o->merge_workers,
                  "Write the matches of N finished workers into the database (one writer), then verify")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_flag("--refine", o->refine,
                "After verification, refine the keypoints across the verified tracks (sub-pixel, appearance only) "
                "into a copy of the database (DATABASE.refined.db unless --refined_database); needs --image_path");
  cmd->add_option("--image_path", o->refinement.image_path, "--refine: the images of the database");
  cmd->add_option("--refined_database", o->refinement.output_path, "--refine: where the refined copy goes");
  cmd->add_flag("--refine_in_place", o->refinement.in_place,
                "--refine: refine the database itself; its extracted keypoints are kept in it (--restore_keypoints)");
  cmd->add_flag("--restore_keypoints", o->restore_keypoints,
                "Only put back the keypoints an in-place refinement replaced, then exit");
  cmd->add_option("--refined_max_error", o->refined_max_error,
                  "--refine: verify the matches again on the refined keypoints at this max error, pixels (0: keep "
                  "the first verification's inliers; in place, the re-verified geometries stay after "
                  "--restore_keypoints)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  AddKeypointRefinementOptions(cmd, o->refinement.refinement);
  cmd->callback([o] { RunColmapMatch(*o); });
}

}  // namespace sceneglue
