// `sceneglue merge`: the outputs of N cluster workers (`extract` / `match`
// with --worker K/N) as one features.h5 / matches.h5, checked against the
// image or pair list. The merged file links the workers' items (no data is
// copied; storage/worker_output.h), so merging again after a rerun costs only
// what is new, and a kill at any moment leaves the previous merged file.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/merge.h"

namespace sceneglue {

void RegisterMergeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("merge", "Merge the outputs of `extract` / `match` workers (--worker K/N) into one file");
  auto o = std::make_shared<MergeOptions>();
  cmd->add_option("--out", o->out, "The --out the workers were given (features.h5 or matches.h5)")->required();
  cmd->add_option("--workers", o->workers, "N, the number of workers")->required()->check(CLI::Range(1, 1 << 20));
  AddPairsFileOption(cmd, o->pairs, "Check that every pair of this list was matched");
  AddImagesDirOption(cmd, o->images, "Check that every image of this folder was extracted");
  AddImageListOption(cmd, o->image_list, "Check that every image of this list was extracted");
  cmd->callback([o] { RunMerge(*o); });
}

}  // namespace sceneglue
