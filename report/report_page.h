// The report page: one HTML file holding its data (JSON), style and script
// inline, so it opens offline from a file:// URL (nothing fetched). The data's
// sections are described in report/assets/report.js, which renders them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sceneglue {

// Bounds that keep a page small and quick to write on large workspaces.
struct ReportLimits {
  size_t max_points = 150000;     // 3D points in the viewer (a uniform subsample above it, said on the page)
  size_t max_thumbnails = 400;    // images with a thumbnail (the first ones by name); 0: none
  int thumbnail_long_side = 160;  // px
  size_t max_pair_pictures = 6;   // match pictures (best, worst and unverified pairs)
  int picture_long_side = 1200;   // px of a whole match picture (both images side by side)
  int jpeg_quality = 80;
  size_t max_matrix_images = 1500;  // above it the pair matrix is left out (said on the page)
  size_t max_query_pictures = 50;   // localization inlier pictures

  void Check() const;
};

// `<\/` for every `</` so a JSON text cannot end the <script> element holding it.
std::string EscapeJsonForScript(const std::string& json);

// The whole page for `data` (see report.js: title, version, command, summary,
// stages, options, notes, cameras, points, images, pairs, pair_pictures,
// histograms, queries, scenes).
std::string RenderReportPage(const nlohmann::json& data);

// Renders and writes atomically; returns the page's size in bytes.
size_t WriteReportPage(const std::string& path, const nlohmann::json& data);

std::string Base64Encode(const std::vector<uint8_t>& bytes);

// A JSON file (summary.json, demo_report.json, _logs.json); throws Error
// naming the file when it cannot be read or parsed.
nlohmann::json ReadJsonFile(const std::string& path);

// A histogram section entry: `num_bins` equal bins over [lo, hi] (values
// outside are clamped into the end bins), or over the values' own range when
// lo >= hi.
nlohmann::json MakeHistogram(const std::string& key, const std::string& title, const std::vector<double>& values,
                             size_t num_bins, double lo = 0, double hi = 0);

}  // namespace sceneglue
