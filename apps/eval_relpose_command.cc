// `sceneglue eval relpose`: relative-pose AUC, precision and matching score of
// matches on GT pairs in SuperGlue's 38-column layout; `sceneglue eval
// relpose-pairs` writes such a file from a model with known cameras.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/eval_relpose.h"

namespace sceneglue {

void RegisterEvalRelposeCommands(CLI::App& eval) {
  auto* cmd = eval.add_subcommand("relpose", "Relative-pose AUC@5/10/20, precision and matching score on GT pairs");
  auto o = std::make_shared<EvalRelposeOptions>();
  AddPairsFileOption(cmd, o->pairs, "GT pairs in SuperGlue's 38-column layout (see `eval relpose-pairs`)")->required();
  AddFeaturesFileOption(cmd, o->features, "features.h5")->required();
  auto* matches = AddMatchesFileOption(cmd, o->matches, "matches.h5");
  auto* database = cmd->add_option("--database", o->database,
                                   "Instead of --matches: a COLMAP database's verified inlier matches (what the mapper "
                                   "gets; --features must hold its keypoints)")
                       ->check(CLI::ExistingFile);
  matches->excludes(database);
  cmd->add_option("--seeds", o->num_seeds, "RANSAC runs per pair (seeds 0..N-1); the report is their mean")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--ransac-px", o->eval.ransac_px, "RANSAC threshold in pixels")->capture_default_str();
  cmd->add_option("--epipolar-threshold", o->eval.epipolar_threshold,
                  "Correct-match threshold on the symmetric epipolar distance (normalised)")
      ->capture_default_str();
  cmd->add_option("--rotation-strata", o->rotation_strata,
                  "Report this many quantile strata of the GT relative rotation (3: terciles; 0: none)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--overlap-model", o->overlap_model,
                  "COLMAP model with 3D points of the pairs' images (e.g. the pseudo-GT): also report strata of the "
                  "pairs' overlap")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--overlap-strata", o->overlap_strata, "Quantile strata of the overlap (with --overlap-model)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  cmd->add_option("--min-stratum-pairs", o->min_stratum_pairs, "A stratum with fewer pairs shows its count, not an AUC")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Write the report (and every pair's errors) as JSON");
  cmd->callback([o] { RunEvalRelpose(*o); });

  auto* gt = eval.add_subcommand("relpose-pairs", "Write GT relative-pose pairs from a model with known cameras");
  auto g = std::make_shared<RelposePairsOptions>();
  AddGtModelOption(gt, g->gt_model, "COLMAP model with the true cameras");
  AddGtStrechaOption(gt, g->gt_strecha, "Folder of Strecha <image>.camera files");
  AddPairsFileOption(gt, g->pairs, "Pairs to write (default: every pair of the model's images)");
  gt->add_option("--min-shared-points", g->min_shared_points,
                 "Instead of --pairs: every pair of the model's images sharing at least this many 3D points "
                 "(0: every pair)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  gt->add_option("--out", g->out, "Output pair file")->required();
  gt->callback([g] { RunRelposePairs(*g); });
}

}  // namespace sceneglue
