// `sceneglue train-pairs`: labelled real training pairs from a reconstruction
// made with a classic matcher (e.g. `sfm --matcher nn`), for `train --real-pairs`.
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/train_pairs.h"
#include "util/progress.h"

namespace sceneglue {

void RegisterTrainPairsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "train-pairs",
      "Label real image pairs from a reconstruction (tracks: matches; geometry: unmatched) for training");
  auto o = std::make_shared<TrainPairsOptions>();
  cmd->add_option("--model", o->model, "COLMAP model made with a classic matcher (e.g. `sfm --matcher nn`)")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddFeaturesFileOption(cmd, o->features,
                        "The features.h5 the model's points2D were imported from (not needed with --attach-features)");
  cmd->add_option("--out", o->out, "Pair-cache file to write (.safetensors)")->required();
  cmd->add_option("--images", o->images,
                  "Image root: images with fewer than --keypoints keypoints are topped up with random ones (else "
                  "their pairs are skipped)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--report", o->report, "JSON report (default: OUT.json)");
  cmd->add_option("--keypoints", o->labels.num_keypoints,
                  "Keypoints kept per image (strongest first); train's --keypoints")
      ->capture_default_str();
  cmd->add_option("--min-shared-points", o->labels.min_shared_points, "Pairs need this many common 3D points")
      ->capture_default_str();
  cmd->add_option("--max-pairs", o->max_pairs, "At most this many pairs, chosen by --sampling (0: all)")
      ->capture_default_str();
  std::map<std::string, RealPairSampling> samplings;
  for (const std::string& name : RealPairSamplingNames()) samplings.emplace(name, ParseRealPairSampling(name));
  cmd->add_option("--sampling", o->sampling,
                  "overlap: an equal share of the pairs from each overlap bin (wide baselines as often as narrow "
                  "ones); spread: evenly over the covisible pairs in image order")
      ->transform(CLI::CheckedTransformer(samplings))
      ->default_str("overlap");
  cmd->add_option("--overlap-bins", o->overlap.bin_edges,
                  "Overlap bin edges (share of an image's 3D points inside the other, the smaller direction)")
      ->delimiter(',')
      ->default_str("0.1,0.3,0.5,0.7,1");
  cmd->add_option("--attach-features", o->attach_features,
                  "Label these features (e.g. `extract --max-keypoints 2048 --resize-max 1024`) instead of the "
                  "model's: its 3D points go to their nearest keypoints")
      ->check(CLI::ExistingFile);
  cmd->add_option("--attach-radius", o->attach_radius_px,
                  "With --attach-features: a 3D point's observation and its keypoint at most this far apart (640-px "
                  "frame)")
      ->capture_default_str();
  cmd->add_option("--unmatched-distance", o->labels.unmatched_distance_px,
                  "Unmatched when no kept keypoint lies this close to the projected depth range (640-px frame)")
      ->capture_default_str();
  cmd->add_option("--reprojection-match", o->labels.reprojection_match_px,
                  "Also match keypoints whose known depths project onto each other within this (640-px frame; 0: "
                  "tracks only)")
      ->capture_default_str();
  cmd->add_option("--max-point-error", o->labels.max_point_error_px,
                  "3D points with a larger mean reprojection error (pixels) label nothing")
      ->capture_default_str();
  AddGtStrechaOption(cmd, o->gt_strecha, "GT cameras (Strecha .camera files) for the label-quality figure");
  AddGtModelOption(cmd, o->gt_model, "GT cameras (COLMAP model) for the label-quality figure");
  cmd->add_option("--quality-threshold", o->quality.epipolar_threshold_px,
                  "Label quality: GT epipolar threshold (640-px frame)")
      ->capture_default_str();
  AddThreadsOption(cmd, o->threads, "Threads (0: all cores)");
  cmd->callback([o] {
    const TrainPairsSummary s = RunTrainPairs(*o);
    std::cout << "wrote " << s.num_pairs << " pairs (" << s.num_covisible_pairs << " covisible, " << s.num_skipped
              << " skipped, " << s.num_topped_up_images << " images topped up) to " << o->out << ": " << s.num_matches
              << " matches, " << s.num_unmatched << " unmatched (" << s.num_unmatched_out_of_view << " out of view), "
              << s.num_ignored << " ignored keypoints in " << FormatDuration(s.seconds) << "\n";
    if (!o->attach_features.empty()) {
      std::cout << "attached " << s.num_attached << " of " << s.num_observations << " 3D point observations to "
                << o->attach_features << "'s keypoints\n";
    }
    if (s.has_quality) {
      std::cout << std::fixed << std::setprecision(2)
                << "label quality against the GT cameras: " << 100 * s.quality.MatchPrecision() << "% of "
                << s.quality.num_matches << " match labels confirmed, " << 100 * s.quality.UnmatchedContradictedShare()
                << "% of " << s.quality.num_unmatched << " unmatched labels contradicted\n";
    }
  });
}

}  // namespace sceneglue
