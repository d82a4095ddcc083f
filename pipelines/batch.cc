// `sceneglue batch`: `sfm` over many scenes, continuing past failures, with
// one summary table (CSV and Markdown).
#include "pipelines/batch.h"
#include "pipelines/option_vocabulary.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include "pipelines/report.h"
#include "pipelines/sfm.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"
#include "util/text_lines.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

struct SceneRow {
  std::string images, workspace, status = "ok", error;
  SfmResult result;
};

// "image_dir workspace" per line, '#' comments; relative paths are relative to the list's folder.
std::vector<SceneRow> ReadScenes(const std::string& path) {
  const fs::path base = fs::path(path).parent_path();
  std::vector<SceneRow> rows;
  ForEachDataLine(path, "scene list", [&](const std::string& line, size_t number) {
    std::istringstream in(line);
    SceneRow row;
    std::string extra;
    SG_CHECK(in >> row.images >> row.workspace && !(in >> extra), path, ":", number,
             ": expected 'image_dir workspace'");
    if (fs::path(row.images).is_relative()) row.images = (base / row.images).string();
    if (fs::path(row.workspace).is_relative()) row.workspace = (base / row.workspace).string();
    rows.push_back(row);
  });
  SG_CHECK(!rows.empty(), path, ": no scenes");
  return rows;
}

}  // namespace

void BatchOptions::Check() const {
  SG_CHECK(!scenes.empty(), "batch: --scenes is required");
  SfmOptions probe = sfm;  // every scene's images and workspace are checked when it runs
  probe.images = ".";
  probe.out = ".";
  probe.Check();
}

BatchSummary RunBatch(const BatchOptions& o) {
  o.Check();
  std::vector<SceneRow> rows = ReadScenes(o.scenes);
  size_t failed = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    SceneRow& row = rows[i];
    std::cout << "=== scene " << i + 1 << "/" << rows.size() << ": " << row.images << " -> " << row.workspace << "\n";
    SfmOptions sfm = o.sfm;
    sfm.images = row.images;
    sfm.out = row.workspace;
    try {
      row.result = RunSfm(sfm);
    } catch (const Error& e) {
      row.status = "failed";
      row.error = e.what();
      ++failed;
      std::cerr << "scene " << row.images << " failed: " << e.what() << "\n";
    }
  }
  std::ostringstream csv, md;
  csv << "images,workspace,status,registered,total,points,mean_track_length,mean_reprojection_error_px,seconds,error\n";
  md << "| scene | status | registered | points | track length | reproj. error (px) | wall time (s) |\n"
     << "|---|---|---:|---:|---:|---:|---:|\n";
  for (const SceneRow& r : rows) {
    const ModelStatistics& s = r.result.best;
    std::string error = r.error;
    for (char& c : error)
      if (c == ',' || c == '\n') c = ';';
    csv << r.images << "," << r.workspace << "," << r.status << "," << s.num_registered_images << ","
        << r.result.num_images << "," << s.num_points3D << "," << FormatFixed(s.mean_track_length, 3) << ","
        << FormatFixed(s.mean_reprojection_error, 3) << "," << FormatFixed(r.result.seconds, 1) << "," << error << "\n";
    md << "| " << r.images << " | " << r.status << " | " << s.num_registered_images << "/" << r.result.num_images
       << " | " << s.num_points3D << " | " << FormatFixed(s.mean_track_length, 2) << " | "
       << FormatFixed(s.mean_reprojection_error, 3) << " | " << FormatFixed(r.result.seconds, 1) << " |\n";
  }
  const std::string out = o.out.empty() ? (fs::path(o.scenes).parent_path() / "batch_summary").string() : o.out;
  const std::string c = csv.str(), m = md.str();
  WriteTextFileAtomically(out + ".csv", c);
  WriteTextFileAtomically(out + ".md", m);
  std::cout << m << "summary: " << out << ".csv, " << out << ".md\n";
  if (o.sfm.report) {
    ReportOptions report;
    report.workspace = out + ".csv";
    WriteReportAfterRun(report);
  }
  SG_CHECK(failed == 0, failed, " of ", rows.size(), " scenes failed (see ", out, ".csv)");
  return {rows.size(), out + ".csv", out + ".md"};
}

}  // namespace sceneglue
