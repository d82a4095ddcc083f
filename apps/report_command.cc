// `sceneglue report`: one self-contained HTML page for a workspace, a
// database + model, or a localization run.
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/option_table_cli.h"
#include "pipelines/option_tables.h"
#include "util/progress.h"

namespace sceneglue {

void RegisterReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "report",
      "One HTML page (offline, self-contained) for a workspace (sfm, batch scene, demo, batch .csv), "
      "a --database with its --model, or a localization run (--poses --reference)");
  auto o = std::make_shared<ReportOptions>();
  AddOptionTable(cmd, o, ReportOptionTable());
  cmd->callback([o] {
    PrintConfiguration("report", *o, ReportOptionTable());
    const ReportSummary s = RunReport(*o);
    std::cout << "report: " << s.path << " (" << FormatFixed(static_cast<double>(s.bytes) / 1e6, 2) << " MB, "
              << s.images << " images, " << s.points_shown << " of " << s.points_total << " points shown, " << s.queries
              << " queries, " << FormatFixed(s.seconds, 2) << " s)\n";
  });
}

}  // namespace sceneglue
