// `sceneglue report`: one self-contained HTML page for a workspace, a
// database + model, or a localization run.
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/report.h"
#include "util/progress.h"

namespace sceneglue {

void RegisterReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "report", "One HTML page (offline, self-contained) for a workspace (sfm, batch scene, demo, batch .csv), "
                "a --database with its --model, or a localization run (--poses --reference)");
  auto o = std::make_shared<ReportOptions>();
  cmd->add_option("workspace", o->workspace, "sfm / batch scene workspace, demo folder, or batch summary .csv");
  cmd->add_option("--database", o->database, "COLMAP database (e.g. what colmap-match filled)");
  cmd->add_option("--model", o->model, "Sparse model folder of the database (mapper output)");
  AddImagesDirOption(cmd, o->images, "Image root folder (thumbnails, match pictures)");
  cmd->add_option("--poses", o->poses, "Localization: poses file written by localize / localize-inloc");
  cmd->add_option("--logs", o->logs, "Localization: its log (default POSES_logs.json)");
  cmd->add_option("--reference", o->reference, "Localization: the reference model the queries were localized in");
  cmd->add_option("--gt", o->gt, "Localization: GT poses file (name qw qx qy qz tx ty tz)");
  cmd->add_option("--gt-model", o->gt_model, "Localization: GT model the reference is aligned to before comparing");
  cmd->add_option("--queries", o->queries, "Localization inlier pictures: the query intrinsics list");
  cmd->add_option("--pairs", o->pairs, "Localization inlier pictures: the query pairs");
  cmd->add_option("--features", o->features, "Localization inlier pictures: the query features.h5");
  cmd->add_option("--matches", o->matches, "Localization inlier pictures: the query matches.h5");
  cmd->add_option("--query-images", o->query_images, "Localization inlier pictures: folder of the query names");
  cmd->add_option("--threshold", o->threshold_px, "Localization: inlier reprojection error (px)")->capture_default_str();
  cmd->add_option("--out", o->out, "Output page (default WS/report.html or beside the database / poses)");
  cmd->add_option("--title", o->title, "Page title");
  cmd->add_option("--max-points", o->limits.max_points, "3D points drawn (subsampled above)")->capture_default_str();
  cmd->add_option("--max-thumbnails", o->limits.max_thumbnails, "Images with a thumbnail")->capture_default_str();
  cmd->add_option("--pair-pictures", o->limits.max_pair_pictures, "Match pictures (best, weakest, unverified pairs)")
      ->capture_default_str();
  cmd->callback([o] {
    const ReportSummary s = RunReport(*o);
    std::cout << "report: " << s.path << " (" << FormatFixed(static_cast<double>(s.bytes) / 1e6, 2) << " MB, "
              << s.images << " images, " << s.points_shown << " of " << s.points_total << " points shown, " << s.queries
              << " queries, " << FormatFixed(s.seconds, 2) << " s)\n";
  });
}

}  // namespace sceneglue
