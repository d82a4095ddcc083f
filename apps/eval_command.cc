// `sceneglue eval homography-dataset`: per pair of a GT-homography dataset,
// the number of matches, precision at a pixel threshold, and the mean corner
// error of the RANSAC homography estimated from the matches.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/eval_homography.h"
#include "training/training_pairs.h"

namespace sceneglue {

void RegisterEvalCommand(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "Evaluate matches against ground truth");
  eval->require_subcommand(1);
  RegisterEvalModelCommand(*eval);
  RegisterEvalLocalizationCommand(*eval);
  RegisterEvalRelposeCommands(*eval);
  auto* cmd = eval->add_subcommand(
      "homography-dataset",
      "Precision and homography error on a dataset with GT homographies (HPatches/Oxford/EVD layout)");
  auto o = std::make_shared<EvalDatasetOptions>();
  cmd->add_option("--dataset", o->dataset, "Dataset folder")->required()->check(CLI::ExistingDirectory);
  AddFeaturesFileOption(cmd, o->features, "features.h5 of the dataset images");
  AddMatchesFileOption(cmd, o->matches, "matches.h5 of the dataset pairs");
  cmd->add_option("--write-pairs", o->write_pairs, "Write the dataset's pair list here (for `sceneglue match`)");
  AddCorrectMatchThresholdOption(cmd, o->threshold_px);
  cmd->add_option("--ransac", o->ransac_px, "RANSAC threshold for the homography estimate")->capture_default_str();
  cmd->callback([o] { RunEvalDataset(*o); });

  auto* homography = eval->add_subcommand(
      "homography", "Precision / recall / F1 / AUC on random-homography pairs made by the training sampler");
  auto h = std::make_shared<EvalHomographyOptions>();
  AddImagesDirOption(homography, h->images, "Image folder");
  homography->add_option("--split", h->split, "A trainer's split.txt: evaluate on its held-out 'val' images")
      ->check(CLI::ExistingFile);
  homography->add_option("--num-pairs", h->num_pairs, "Pairs")->check(CLI::Range(1, 1000000))->capture_default_str();
  AddSeedOption(homography, h->seed, "Seed of the pair sampler");
  AddMaxKeypointsOption(homography, h->max_keypoints, 16, 1 << 16, "SIFT keypoints per image");
  homography->add_flag("--rendered", h->rendered,
                       "Rendered 3D pairs (occlusions, wide baselines) scored against their labels; no corner AUC");
  AddMatcherOption(homography, h->matcher);
  AddWeightsOption(homography, h->weights);
  AddPrecisionOption(homography, h->precision);
  AddMatchThresholdOption(homography, h->match_threshold);
  AddPruneVisibilityOption(homography, h->prune_visibility);
  AddPruneSignalOption(homography, h->prune_signal);
  AddRatioOption(homography, h->ratio, "nn: Lowe ratio (mutual check always on)");
  AddCorrectMatchThresholdOption(homography, h->threshold_px);
  AddSamplerOption(
      homography, h->sampler,
      "Pair sampler: narrow (the trainer's old one) | broad | rotation (45-315 deg only) | scale (0.2-0.9 only)");
  homography->add_option("--out", h->out, "Write the report as JSON");
  homography->callback([h] { RunEvalHomography(*h); });
}

}  // namespace sceneglue
