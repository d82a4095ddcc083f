// `sceneglue pairs`: write an HLoc pair file.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/pairs.h"

namespace sceneglue {

void RegisterPairsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("pairs", "Write an HLoc pair file: exhaustive, sequential, retrieval (VLAD), covisibility or poses");
  auto o = std::make_shared<PairsOptions>();
  cmd->add_option("method", o->method, "exhaustive | sequential | retrieval | covisibility | poses")
      ->required()
      ->check(CLI::IsMember(PairMethodNames({})));
  AddFeaturesFileOption(cmd, o->features, "retrieval: features.h5 (RootSIFT) of all images");
  cmd->add_option("--clusters", o->clusters, "retrieval: VLAD vocabulary size")->check(CLI::Range(2, 4096))->capture_default_str();
  AddImagesDirOption(cmd, o->images, "Image root (all images, recursive)");
  AddImageListOption(cmd, o->image_list, "Image names, one per line");
  cmd->add_option("--ref-list", o->ref_list, "exhaustive / retrieval: pair every image with these instead (database)")->check(CLI::ExistingFile);
  cmd->add_option("--model", o->model, "covisibility / poses: COLMAP model folder")->check(CLI::ExistingDirectory);
  AddNumMatchedOption(cmd, o->num_matched, "Pairs per image (sequential: overlap)");
  cmd->add_option("--max-angle", o->max_angle, "poses: max viewing-angle difference, degrees")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  cmd->add_flag("--quadratic", o->quadratic, "sequential: also pair i with i + 2^k");
  AddLoopClosureOption(cmd, o->loop_closure, "sequential: add each image's top-k VLAD neighbours (needs --features)");
  cmd->add_option("--out", o->out, "Output pair file")->required();
  cmd->callback([o] { RunPairs(*o); });
}

}  // namespace sceneglue
