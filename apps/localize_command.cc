// `sceneglue localize` (HLoc's localize_sfm) and `sceneglue eval localization`.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/localize.h"

namespace sceneglue {

void RegisterLocalizeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("localize", "Localize query images in a reference SfM model (P3P LO-RANSAC + refinement)");
  auto o = std::make_shared<LocalizeOptions>();
  AddReferenceModelOption(cmd, o->reference, "Reference COLMAP model")->required();
  cmd->add_option("--queries", o->queries, "Query list(s) with intrinsics, 'name MODEL W H params...' (a glob is allowed)")->required();
  AddPairsFileOption(cmd, o->pairs, "Retrieval pairs: 'query reference' per line")->required();
  AddFeaturesFileOption(cmd, o->features, "features.h5 holding the queries")->required();
  AddMatchesFileOption(cmd, o->matches, "matches.h5 of the pairs")->required();
  cmd->add_option("--out", o->out, "Poses file: 'name qw qx qy qz tx ty tz' (cam_from_world)")->required();
  cmd->add_option("--log", o->log, "Per-query JSON log (default: OUT_logs.json)");
  cmd->add_option("--threshold", o->threshold, "RANSAC reprojection threshold, pixels")->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  cmd->add_flag("--covisibility-clustering", o->covisibility_clustering, "Localize against each covisibility cluster, keep the best");
  cmd->add_flag("--refine", o->refine,
                "Refine the query keypoints against the reference observations they match before PnP (sub-pixel, "
                "appearance only); needs --images");
  cmd->add_option("--images", o->images, "--refine: root folder of the query image names");
  cmd->add_option("--features-ref", o->features_ref,
                  "--refine: the reference images' features (their keypoint scales and orientations; default: "
                  "--features)");
  cmd->add_option("--images-ref", o->images_ref, "--refine: root folder of the reference image names (default: --images)");
  AddKeypointRefinementOptions(cmd, o->refinement);
  cmd->add_flag("--skip-failed", o->skip_failed, "Omit queries without a pose (default: top retrieved image's pose)");
  cmd->add_option("--names", o->names, "Names written: basename | camera (parent/basename) | full")
      ->check(CLI::IsMember({"basename", "camera", "full"}))
      ->capture_default_str();
  cmd->add_flag("--prepend-camera-name{camera}", o->names, "Same as --names camera (HLoc's prepend_camera_name)");
  AddThreadsOption(cmd, o->threads, "Worker threads (0: all cores)");
  cmd->callback([o] { RunLocalize(*o); });
}

void RegisterEvalLocalizationCommand(CLI::App& eval) {
  auto* cmd = eval.add_subcommand("localization", "Recall of estimated query poses against GT poses");
  auto o = std::make_shared<EvalLocalizationOptions>();
  cmd->add_option("--poses", o->poses, "Estimated poses file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--gt", o->gt, "GT poses file (same format)")->check(CLI::ExistingFile);
  AddGtModelOption(cmd, o->gt_model, "GT as a COLMAP model (its images' poses)");
  cmd->add_option("--align-model", o->align_model,
                  "The model the poses were estimated in: aligned to the GT by its cameras first")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--thresholds", o->thresholds, "aachen | inloc | \"m,deg;m,deg;...\"")->capture_default_str();
  cmd->callback([o] { RunEvalLocalization(*o); });
}

}  // namespace sceneglue
