// `sceneglue eval model`: a reconstruction against ground-truth cameras
// (a COLMAP model or a folder of Strecha .camera files), after similarity
// alignment; `sceneglue convert strecha` writes such GT as a COLMAP model.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/eval_model.h"

namespace sceneglue {

void RegisterEvalModelCommand(CLI::App& eval) {
  auto* cmd = eval.add_subcommand("model", "Camera errors of a reconstruction against GT cameras, after alignment");
  auto o = std::make_shared<EvalModelOptions>();
  cmd->add_option("--model", o->model, "Reconstruction (COLMAP model folder)")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddGtModelOption(cmd, o->gt_model, "GT as a COLMAP model");
  AddGtStrechaOption(cmd, o->gt_strecha, "GT as a folder of Strecha <image>.camera files");
  cmd->callback([o] { RunEvalModel(*o); });
}

}  // namespace sceneglue
