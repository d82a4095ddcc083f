// `sceneglue report`: gathers what a command left behind into the report
// page's data (report/) and writes one self-contained HTML file.
#include "pipelines/report.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "report/database_report.h"
#include "report/localization_report.h"
#include "report/reconstruction_report.h"
#include "scene/model_io.h"
#include "sceneglue/version.h"
#include "util/command_line.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/text_lines.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

std::string NowUtc() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  return text;
}

void AddRow(nlohmann::json& summary, const std::string& key, const std::string& label, const nlohmann::json& value) {
  summary.push_back({{"key", key}, {"label", label}, {"value", value}});
}

void AppendAll(nlohmann::json& to, const nlohmann::json& from) {
  for (const auto& item : from) to.push_back(item);
}

// The model a workspace's summary names; it may have moved with the
// workspace, so fall back to the same folder name under WS/sparse.
std::string ResolveModelDir(const fs::path& ws, const std::string& recorded) {
  if (recorded.empty()) return "";
  if (IsModelDir(recorded)) return recorded;
  const fs::path moved = ws / "sparse" / fs::path(recorded).filename();
  return IsModelDir(moved.string()) ? moved.string() : recorded;
}

// Cameras, points, histograms, the pair matrix and the image table from a
// database and/or a model; returns the model it read (empty without one) so
// callers do not read it again.
Reconstruction AddModelAndDatabase(nlohmann::json& data, const std::string& database, const std::string& model_dir,
                                   const std::string& images_dir, const ReportLimits& limits,
                                   std::vector<std::string>& notes, ReportSummary& summary) {
  Reconstruction model;
  std::map<std::string, ImageModelStats> stats;
  if (!model_dir.empty()) {
    model = ReadModel(model_dir);
    stats = ComputeImageModelStats(model);
    const nlohmann::json r = DescribeReconstruction(model, stats, limits);
    data["cameras"] = r["cameras"];
    data["points"] = r["points"];
    AppendAll(data["histograms"], r["histograms"]);
    summary.points_total = r["points"]["total"].get<size_t>();
    summary.points_shown = r["points"]["shown"].get<size_t>();
  }
  std::vector<std::string> names;
  std::vector<size_t> keypoints, verified_pairs;
  if (!database.empty()) {
    const DatabaseReport db = ReadDatabaseReport(database);
    names = db.names, keypoints = db.keypoints, verified_pairs = db.verified_pairs;
    const nlohmann::json matrix = DescribePairMatrix(db, limits);
    if (matrix.is_null()) {
      notes.push_back("pair matrix left out: " + std::to_string(db.names.size()) + " images (more than " +
                      std::to_string(limits.max_matrix_images) + ")");
    } else {
      data["pairs"] = matrix;
    }
    AppendAll(data["histograms"], DescribePairHistograms(db));
    if (!images_dir.empty()) data["pair_pictures"] = DescribePairPictures(database, db, images_dir, limits, notes);
  } else {
    for (const auto& [id, image] : model.images) names.push_back(image.name);
    std::sort(names.begin(), names.end());
  }
  const std::vector<std::string> thumbnails =
      images_dir.empty() ? std::vector<std::string>(names.size()) : MakeThumbnails(names, images_dir, limits);
  if (!images_dir.empty() && names.size() > limits.max_thumbnails) {
    notes.push_back("thumbnails of the first " + std::to_string(limits.max_thumbnails) + " images only");
  }
  nlohmann::json rows = nlohmann::json::array();
  for (size_t i = 0; i < names.size(); ++i) {
    const auto s = stats.find(names[i]);
    nlohmann::json row = {{"name", names[i]}, {"registered", s != stats.end()}};
    if (!keypoints.empty()) row["keypoints"] = keypoints[i], row["matched_pairs"] = verified_pairs[i];
    if (s != stats.end()) {
      row["observations"] = s->second.observations;
      row["reprojection_error_px"] = s->second.reprojection_error_px;
    }
    if (!thumbnails[i].empty()) row["thumbnail"] = thumbnails[i];
    rows.push_back(row);
  }
  data["images"] = rows;
  summary.images = names.size();
  return model;
}

// Summary rows of a model: ModelStatistics, what `model_analyzer` and the
// commands print.
void AddModelSummary(nlohmann::json& summary, const Reconstruction& model, size_t num_images) {
  const ModelStatistics s = ComputeModelStatistics(model);
  if (num_images > 0) AddRow(summary, "images", "images", num_images);
  AddRow(summary, "registered_images", "registered images", s.num_registered_images);
  AddRow(summary, "points3D", "3D points", s.num_points3D);
  AddRow(summary, "observations", "observations", s.num_observations);
  AddRow(summary, "mean_track_length", "mean track length", s.mean_track_length);
  AddRow(summary, "mean_reprojection_error_px", "mean reprojection error (px)", s.mean_reprojection_error);
}

// An `sfm` / `batch` scene workspace: summary.json is what the run printed.
void DescribeSfmWorkspace(nlohmann::json& data, const fs::path& ws, const ReportOptions& o,
                          std::vector<std::string>& notes, ReportSummary& summary) {
  const nlohmann::json s = ReadJsonFile((ws / "summary.json").string());
  data["title"] = o.title.empty() ? "sfm: " + fs::absolute(ws).lexically_normal().filename().string() : o.title;
  if (s.contains("command")) data["command"] = s["command"];
  if (s.contains("sceneglue_version")) data["version"] = s["sceneglue_version"];
  nlohmann::json& rows = data["summary"];
  AddRow(rows, "images", "images", s.at("images"));
  AddRow(rows, "pairs", "pairs", s.at("pairs"));
  nlohmann::json best;
  for (const auto& m : s.at("models")) {
    if (m.at("path") == s.at("best_model")) best = m;
  }
  if (!best.is_null()) {
    AddRow(rows, "registered_images", "registered images", best.at("registered_images"));
    AddRow(rows, "points3D", "3D points", best.at("points3D"));
    AddRow(rows, "observations", "observations", best.at("observations"));
    AddRow(rows, "mean_track_length", "mean track length", best.at("mean_track_length"));
    AddRow(rows, "mean_reprojection_error_px", "mean reprojection error (px)", best.at("mean_reprojection_error_px"));
  } else {
    notes.push_back("the mapper made no model");
  }
  AddRow(rows, "models", "models", s.at("models").size());
  double seconds = 0;
  for (const auto& stage : s.at("stages")) seconds += stage.value("seconds", 0.0);
  AddRow(rows, "seconds", "wall time (s)", seconds);
  data["stages"] = s.at("stages");
  nlohmann::json options = s.value("options", nlohmann::json::object());
  for (const char* key : {"matcher", "conf", "verification", "colmap_version"}) {
    if (s.contains(key)) options[key] = s[key];
  }
  data["options"] = options;
  const std::string images = !o.images.empty() ? o.images : s.value("images_dir", std::string());
  if (images.empty()) notes.push_back("no thumbnails or match pictures: the image folder is unknown (give --images)");
  const std::string model_dir = best.is_null() ? "" : ResolveModelDir(ws, s.value("best_model", std::string()));
  AddModelAndDatabase(data, (ws / "database.db").string(), model_dir, images, o.limits, notes, summary);
}

void AddLocalization(nlohmann::json& data, const LocalizationReportInput& in, const ReportLimits& limits,
                     std::vector<std::string>& notes, ReportSummary& summary) {
  const nlohmann::json l = DescribeLocalization(in, limits, notes);
  data["queries"] = l["queries"];
  AppendAll(data["summary"], l["summary"]);
  summary.queries = l["queries"].size();
}

// A `demo` folder: demo_report.json, the sfm workspace and the localized queries.
void DescribeDemo(nlohmann::json& data, const fs::path& root, const ReportOptions& o, std::vector<std::string>& notes,
                  ReportSummary& summary) {
  const nlohmann::json d = ReadJsonFile((root / "demo_report.json").string());
  const fs::path ws = root / "sfm";
  const nlohmann::json s = ReadJsonFile((ws / "summary.json").string());
  data["title"] = o.title.empty() ? "demo: " + fs::absolute(root).lexically_normal().filename().string() : o.title;
  if (d.contains("command")) data["command"] = d["command"];
  if (d.contains("sceneglue_version")) data["version"] = d["sceneglue_version"];
  nlohmann::json& rows = data["summary"];
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"images", "images"},
      {"registered_images", "registered images"},
      {"points3D", "3D points"},
      {"median_position_error_m", "median camera position error (m)"},
      {"median_rotation_error_deg", "median camera rotation error (deg)"},
      {"max_position_error_m", "max camera position error (m)"},
      {"seconds", "wall time of SfM (s)"}};
  for (const auto& [key, label] : keys) {
    if (d.contains(key)) AddRow(rows, key, label, d[key]);
  }
  const nlohmann::json recall = d.value("query_recall_aachen", nlohmann::json::array());
  const char* thresholds[] = {"0.25 m, 2 deg", "0.5 m, 5 deg", "5 m, 10 deg"};
  for (size_t i = 0; i < recall.size() && i < 3; ++i) {
    AddRow(rows, "query_recall_aachen_" + std::to_string(i), std::string("query recall at ") + thresholds[i],
           recall[i]);
  }
  data["stages"] = s.at("stages");
  data["options"] = {{"matcher", d.value("matcher", std::string())},
                     {"colmap_version", s.value("colmap_version", std::string())}};
  const std::string model_dir = ResolveModelDir(ws, s.value("best_model", std::string()));
  const fs::path scene = root / "scene";
  const Reconstruction reference = AddModelAndDatabase(data, (ws / "database.db").string(), model_dir,
                                                       (scene / "mapping").string(), o.limits, notes, summary);
  if (fs::exists(ws / "query_poses.txt")) {
    LocalizationReportInput in;
    in.poses = (ws / "query_poses.txt").string();
    in.reference = &reference;
    in.gt = (scene / "query_poses.txt").string();
    in.gt_model = (scene / "gt_model").string();
    in.queries = (ws / "query_intrinsics.txt").string();
    in.pairs = (ws / "pairs_query_registered.txt").string();
    in.features = (ws / "query_features.h5").string();
    in.matches = (ws / "matches_query.h5").string();
    in.query_images = scene.string();
    AddLocalization(data, in, o.limits, notes, summary);
  }
}

// A batch summary (.csv): one row per scene, linking each scene's page.
void DescribeBatch(nlohmann::json& data, const fs::path& csv, const fs::path& out, const ReportOptions& o) {
  data["title"] = o.title.empty() ? "batch: " + csv.stem().string() : o.title;
  nlohmann::json scenes = nlohmann::json::array();
  size_t ok = 0;
  std::vector<std::string> header;
  ForEachDataLine(csv.string(), "batch summary", [&](const std::string& line, size_t number) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream in(line);
    while (std::getline(in, field, ',')) fields.push_back(field);
    if (header.empty()) {
      header = fields;
      return;
    }
    SG_CHECK(fields.size() + 1 >= header.size(), csv.string(), ":", number, ": expected ", header.size(),
             " fields, got ", fields.size());
    nlohmann::json row = nlohmann::json::object();
    for (size_t i = 0; i < header.size() && i < fields.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(fields[i].c_str(), &end);
      if (!fields[i].empty() && end && *end == '\0') {
        row[header[i]] = v;
      } else {
        row[header[i]] = fields[i];
      }
    }
    const fs::path page = fs::path(row.value("workspace", std::string())) / "report.html";
    if (fs::exists(page)) row["report"] = fs::relative(page, fs::absolute(out).parent_path()).string();
    ok += row.value("status", std::string()) == "ok";
    scenes.push_back(row);
  });
  SG_CHECK(!header.empty(), csv.string(), ": empty batch summary");
  data["scenes"] = scenes;
  AddRow(data["summary"], "scenes", "scenes", scenes.size());
  AddRow(data["summary"], "scenes_ok", "reconstructed", ok);
}

}  // namespace

void ReportOptions::Check() const {
  limits.Check();
  SG_CHECK(!workspace.empty() || !database.empty() || !poses.empty(),
           "report: give a workspace, or --database (with --model, --images), or --poses with --reference");
  SG_CHECK(workspace.empty() || database.empty(), "report: give a workspace or --database, not both");
  SG_CHECK(poses.empty() || !reference.empty() || !model.empty(),
           "report: --poses needs --reference (the model the queries were localized in)");
  SG_CHECK(threshold_px > 0, "report: --threshold must be > 0, got ", threshold_px);
}

ReportSummary RunReport(const ReportOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  ReportSummary summary;
  nlohmann::json data = {{"version", SCENEGLUE_VERSION},
                         {"created", NowUtc()},
                         {"summary", nlohmann::json::array()},
                         {"histograms", nlohmann::json::array()}};
  std::vector<std::string> notes;
  fs::path out;
  if (!o.workspace.empty()) {
    const fs::path ws = o.workspace;
    SG_CHECK(fs::exists(ws), "report: ", o.workspace, " does not exist");
    if (fs::is_regular_file(ws) && ws.extension() == ".csv") {
      out = o.out.empty() ? fs::path(ws).replace_extension(".html") : fs::path(o.out);
      DescribeBatch(data, ws, out, o);
    } else if (fs::exists(ws / "demo_report.json")) {
      out = o.out.empty() ? ws / "report.html" : fs::path(o.out);
      DescribeDemo(data, ws, o, notes, summary);
    } else if (fs::exists(ws / "summary.json")) {
      out = o.out.empty() ? ws / "report.html" : fs::path(o.out);
      DescribeSfmWorkspace(data, ws, o, notes, summary);
    } else {
      SG_THROW("report: ", o.workspace, " has no summary.json (an sfm / batch scene) or demo_report.json (a demo) ",
               "and is not a batch summary .csv");
    }
  } else if (!o.database.empty()) {
    out = o.out.empty() ? fs::path(o.database).parent_path() / "report.html" : fs::path(o.out);
    data["title"] = o.title.empty() ? "database: " + fs::path(o.database).filename().string() : o.title;
    if (o.images.empty()) notes.push_back("no thumbnails or match pictures: give --images");
    const Reconstruction model = AddModelAndDatabase(data, o.database, o.model, o.images, o.limits, notes, summary);
    if (!o.model.empty()) AddModelSummary(data["summary"], model, summary.images);
  } else {
    out = o.out.empty() ? fs::path(o.poses).parent_path() / "report.html" : fs::path(o.out);
    data["title"] = o.title.empty() ? "localization: " + fs::path(o.poses).filename().string() : o.title;
  }
  if (!o.poses.empty() && !data.contains("queries")) {
    const Reconstruction reference = ReadModel(o.reference.empty() ? o.model : o.reference);
    LocalizationReportInput in;
    in.poses = o.poses, in.logs = o.logs, in.reference = &reference, in.gt = o.gt, in.gt_model = o.gt_model;
    in.queries = o.queries, in.pairs = o.pairs, in.features = o.features, in.matches = o.matches;
    in.query_images = o.query_images, in.threshold_px = o.threshold_px;
    if (!data.contains("cameras")) {
      const nlohmann::json r = DescribeReconstruction(reference, ComputeImageModelStats(reference), o.limits);
      data["cameras"] = r["cameras"], data["points"] = r["points"];
      summary.points_total = r["points"]["total"].get<size_t>();
      summary.points_shown = r["points"]["shown"].get<size_t>();
    }
    AddLocalization(data, in, o.limits, notes, summary);
  }
  const std::string command = CommandLine();
  if (!command.empty() && !data.contains("command")) data["command"] = command;
  data["notes"] = notes;
  const fs::path folder = fs::absolute(out).parent_path();
  fs::create_directories(folder);
  summary.path = out.string();
  summary.bytes = WriteReportPage(summary.path, data);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

void WriteReportAfterRun(const ReportOptions& options) {
  try {
    const ReportSummary s = RunReport(options);
    std::cout << "report: " << s.path << " (" << FormatFixed(static_cast<double>(s.bytes) / 1e6, 1) << " MB, "
              << FormatFixed(s.seconds, 1) << " s)\n";
  } catch (const Error& e) {
    std::cerr << "warning: no report written: " << e.what() << "\n";
  }
}

}  // namespace sceneglue
