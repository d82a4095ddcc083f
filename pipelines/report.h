// `sceneglue report` as a function: one self-contained HTML page for what a
// command left behind (report/ renders it).
//   workspace  an `sfm` / `batch` scene workspace (summary.json), a `demo`
//              folder (demo_report.json), or a batch summary (.csv);
//   database + model + images  e.g. what `colmap-match` and the mapper leave;
//   poses + reference (+ logs, gt, ...)  a `localize` / `localize-inloc` run.
#pragma once

#include <cstddef>
#include <string>

#include "report/report_page.h"

namespace sceneglue {

struct ReportOptions {
  std::string workspace;
  std::string database, model, images;  // model: a sparse model folder (optional with a database)
  // Localization: the poses file, its log (default poses + "_logs.json"),
  // the reference model, optional GT poses (and the GT model to align the
  // reference to), and for inlier pictures localize's inputs.
  std::string poses, logs, reference, gt, gt_model;
  std::string queries, pairs, features, matches, query_images;
  double threshold_px = 12.0;
  std::string out;    // default: WS/report.html, else report.html beside the database / poses
  std::string title;  // default: from the workspace
  ReportLimits limits;

  void Check() const;
};

struct ReportSummary {
  std::string path;
  size_t bytes = 0;
  double seconds = 0;
  size_t images = 0, points_total = 0, points_shown = 0, queries = 0;
};

// Throws Error naming the missing or malformed file.
ReportSummary RunReport(const ReportOptions& options);

// What sfm / batch / demo call at their end: writes the page, prints its path;
// a failure is a warning (the run's results stand), never an exception.
void WriteReportAfterRun(const ReportOptions& options);

}  // namespace sceneglue
