// `sceneglue batch`: `sfm` over many scenes, continuing past failures, with
// one summary table (CSV and Markdown).
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/batch.h"
#include "pipelines/option_tables.h"

namespace sceneglue {

void RegisterBatchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("batch", "Run sfm for every scene of a list; one summary table");
  auto o = std::make_shared<BatchOptions>();
  cmd->add_option("--scenes", o->scenes, "Scene list: 'image_dir workspace' per line")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Summary path prefix (default: batch_summary beside the list)");
  // sfm's options but the ones the scene list gives per scene.
  static const OptionTable<SfmOptions> sfm_options = [] {
    OptionTable<SfmOptions> t;
    t.Include(SfmOptionTable(), [](SfmOptions& s) -> SfmOptions& { return s; }, {"images", "out", "pairs"});
    return t;
  }();
  AddOptionTable(cmd, std::shared_ptr<SfmOptions>(o, &o->sfm), sfm_options);
  cmd->callback([o] {
    PrintConfiguration("batch", o->sfm, sfm_options);
    RunBatch(*o);
  });
}

}  // namespace sceneglue
