// `sceneglue localize` (HLoc's localize_sfm) and `sceneglue eval localization`.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterLocalizeCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("localize", "Localize query images in a reference SfM model (P3P LO-RANSAC + refinement)");
  auto o = std::make_shared<LocalizeOptions>();
  AddOptionTable(cmd, o, LocalizeOptionTable());
  cmd->callback([o] {
    PrintConfiguration("localize", *o, LocalizeOptionTable());
    RunLocalize(*o);
  });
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
