#include "report/report_page.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {

// report/assets/*, embedded by cmake/EmbedText.cmake.
extern const char kReportJs[];
extern const char kReportCss[];

void ReportLimits::Check() const {
  SG_CHECK(thumbnail_long_side >= 16 && thumbnail_long_side <= 1024,
           "report: thumbnail size must be in [16, 1024] px, got ", thumbnail_long_side);
  SG_CHECK(picture_long_side >= 64 && picture_long_side <= 8192, "report: picture size must be in [64, 8192] px, got ",
           picture_long_side);
  SG_CHECK(jpeg_quality >= 10 && jpeg_quality <= 100, "report: JPEG quality must be in [10, 100], got ", jpeg_quality);
  SG_CHECK(max_matrix_images >= 2, "report: the pair matrix needs room for >= 2 images, got ", max_matrix_images);
}

std::string EscapeJsonForScript(const std::string& json) {
  std::string out;
  out.reserve(json.size() + 16);
  for (size_t i = 0; i < json.size(); ++i) {
    out += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') out += '\\';
  }
  return out;
}

std::string RenderReportPage(const nlohmann::json& data) {
  const std::string title = data.value("title", std::string("sceneglue report"));
  std::string escaped_title;
  for (char c : title) {
    if (c == '<')
      escaped_title += "&lt;";
    else if (c == '>')
      escaped_title += "&gt;";
    else if (c == '&')
      escaped_title += "&amp;";
    else
      escaped_title += c;
  }
  // Non-ASCII names survive as UTF-8; invalid bytes become U+FFFD instead of throwing.
  const std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string page;
  page.reserve(json.size() + 64 * 1024);
  page +=
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
      "style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n<title>";
  page += escaped_title;
  page += "</title>\n<style>\n";
  page += kReportCss;
  page += "</style></head>\n<body>\n<main id=\"app\"></main>\n<script type=\"application/json\" id=\"report-data\">";
  page += EscapeJsonForScript(json);
  page += "</script>\n<script>\n";
  page += kReportJs;
  page += "</script>\n</body></html>\n";
  return page;
}

size_t WriteReportPage(const std::string& path, const nlohmann::json& data) {
  const std::string page = RenderReportPage(data);
  WriteTextFileAtomically(path, page);
  return page.size();
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  SG_CHECK(in, "report: cannot read ", path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    SG_THROW(path, ": not valid JSON: ", e.what());
  }
}

std::string Base64Encode(const std::vector<uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = bytes[i], b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0,
                   b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

nlohmann::json MakeHistogram(const std::string& key, const std::string& title, const std::vector<double>& values,
                             size_t num_bins, double lo, double hi) {
  SG_CHECK(num_bins > 0, "histogram ", key, ": needs >= 1 bin");
  if (lo >= hi) {
    if (values.empty()) {
      lo = 0, hi = 1;
    } else {
      const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
      lo = *mn, hi = *mx > *mn ? *mx : *mn + 1;
    }
  }
  std::vector<size_t> counts(num_bins, 0);
  const double width = (hi - lo) / static_cast<double>(num_bins);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    const double bin = std::floor((v - lo) / width);
    ++counts[static_cast<size_t>(std::clamp(bin, 0.0, static_cast<double>(num_bins - 1)))];
  }
  std::vector<double> edges(num_bins + 1);
  for (size_t i = 0; i <= num_bins; ++i) edges[i] = lo + width * static_cast<double>(i);
  return {{"key", key}, {"title", title}, {"edges", edges}, {"counts", counts}, {"total", values.size()}};
}

}  // namespace sceneglue
