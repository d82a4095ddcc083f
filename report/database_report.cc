#include "report/database_report.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "colmap_bridge/database.h"
#include "features/sift_extractor.h"
#include "report/match_picture.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr size_t kPairHistogramBins = 20;
const cv::Scalar kRawMatchColor(0, 150, 255);  // BGR orange
const cv::Scalar kInlierColor(60, 190, 60);    // BGR green

std::vector<Eigen::Vector2d> KeypointPixels(const ColmapDatabase& db, uint32_t image_id) {
  std::vector<Eigen::Vector2d> xy;
  const auto blob = db.ReadKeypoints(image_id);
  if (!blob) return xy;
  for (size_t i = 0; i < blob->Size(); ++i) {
    xy.push_back(FromColmapPixel({blob->data[i * blob->cols], blob->data[i * blob->cols + 1]}));
  }
  return xy;
}

// The JPEG decoder's own downscaling (1/2, 1/4, 1/8) makes thumbnails of
// large photos cheap.
cv::Mat ReadColorForSize(const std::string& path, int long_side) {
  cv::Mat full = cv::imread(path, cv::IMREAD_REDUCED_COLOR_8);
  if (full.empty()) return full;
  if (std::max(full.cols, full.rows) >= long_side) return full;
  for (int flag : {cv::IMREAD_REDUCED_COLOR_4, cv::IMREAD_REDUCED_COLOR_2, cv::IMREAD_COLOR}) {
    full = cv::imread(path, flag);
    if (full.empty() || std::max(full.cols, full.rows) >= long_side) return full;
  }
  return full;
}

}  // namespace

DatabaseReport ReadDatabaseReport(const std::string& database_path) {
  SG_CHECK(std::filesystem::is_regular_file(database_path), "report: no database at ", database_path);
  const ColmapDatabase db(database_path);
  std::vector<DatabaseImage> images = db.ReadImages();
  std::sort(images.begin(), images.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  DatabaseReport report;
  std::map<uint32_t, size_t> index_of;
  for (const DatabaseImage& image : images) {
    index_of[image.image_id] = report.names.size();
    report.names.push_back(image.name);
    const auto keypoints = db.ReadKeypoints(image.image_id);
    report.keypoints.push_back(keypoints ? keypoints->Size() : 0);
  }
  report.verified_pairs.assign(report.names.size(), 0);
  std::map<ImagePairId, DatabasePairCount> pairs;
  auto entry = [&](ImagePairId id) -> DatabasePairCount& {
    const auto [a, b] = ImageIdsFromPairId(id);
    DatabasePairCount& p = pairs[id];
    SG_CHECK(index_of.count(a) && index_of.count(b), database_path, ": pair ", a, " ", b, " names an unknown image");
    p.index0 = index_of.at(a), p.index1 = index_of.at(b);
    return p;
  };
  // Counts from the tables' `rows` columns: the blobs are not read.
  for (const auto& [id, rows] : db.ReadMatchCounts()) entry(id).raw_matches = rows;
  for (const auto& [id, rows] : db.ReadInlierCounts()) {
    DatabasePairCount& p = entry(id);
    p.inliers = rows;
    if (p.inliers > 0) ++report.verified_pairs[p.index0], ++report.verified_pairs[p.index1];
  }
  for (const auto& [id, p] : pairs) report.pairs.push_back(p);
  return report;
}

nlohmann::json DescribePairMatrix(const DatabaseReport& report, const ReportLimits& limits) {
  if (report.names.size() > limits.max_matrix_images) return nullptr;
  nlohmann::json raw = nlohmann::json::array(), verified = nlohmann::json::array();
  size_t num_verified = 0;
  for (const DatabasePairCount& p : report.pairs) {
    if (p.raw_matches > 0) raw.push_back({p.index0, p.index1, p.raw_matches});
    if (p.inliers > 0) verified.push_back({p.index0, p.index1, p.inliers}), ++num_verified;
  }
  return {{"names", report.names},
          {"raw", raw},
          {"verified", verified},
          {"num_pairs", report.pairs.size()},
          {"num_verified", num_verified}};
}

nlohmann::json DescribePairHistograms(const DatabaseReport& report) {
  std::vector<double> raw, inliers;
  for (const DatabasePairCount& p : report.pairs) {
    raw.push_back(static_cast<double>(p.raw_matches));
    inliers.push_back(static_cast<double>(p.inliers));
  }
  return nlohmann::json::array(
      {MakeHistogram("matches_per_pair", "matches per pair", raw, kPairHistogramBins),
       MakeHistogram("inliers_per_pair", "verified inliers per pair", inliers, kPairHistogramBins)});
}

nlohmann::json DescribePairPictures(const std::string& database_path, const DatabaseReport& report,
                                    const std::string& images_dir, const ReportLimits& limits,
                                    std::vector<std::string>& notes) {
  nlohmann::json pictures = nlohmann::json::array();
  if (limits.max_pair_pictures == 0 || report.pairs.empty()) return pictures;
  std::vector<const DatabasePairCount*> verified, failed;
  for (const DatabasePairCount& p : report.pairs) (p.inliers > 0 ? verified : failed).push_back(&p);
  std::sort(verified.begin(), verified.end(), [](auto* a, auto* b) { return a->inliers > b->inliers; });
  std::sort(failed.begin(), failed.end(), [](auto* a, auto* b) { return a->raw_matches > b->raw_matches; });
  // A third each: the best verified, the weakest verified, the unverified with most matches.
  const size_t per_kind = std::max<size_t>(1, limits.max_pair_pictures / 3);
  std::vector<std::pair<const DatabasePairCount*, std::string>> chosen;
  auto take = [&](const DatabasePairCount* p, const std::string& why) {
    if (chosen.size() >= limits.max_pair_pictures) return;
    for (const auto& c : chosen)
      if (c.first == p) return;
    chosen.emplace_back(p, why);
  };
  for (size_t i = 0; i < std::min(per_kind, verified.size()); ++i) take(verified[i], "most inliers");
  for (size_t i = 0; i < std::min(per_kind, verified.size()); ++i)
    take(verified[verified.size() - 1 - i], "fewest inliers");
  for (size_t i = 0; i < std::min(per_kind, failed.size()); ++i) {
    if (failed[i]->raw_matches > 0) take(failed[i], "not verified");
  }
  const ColmapDatabase db(database_path);
  for (const auto& [p, why] : chosen) {
    const std::string& name0 = report.names[p->index0];
    const std::string& name1 = report.names[p->index1];
    const auto image0 = db.FindImage(name0), image1 = db.FindImage(name1);
    cv::Mat gray0, gray1;
    try {
      gray0 = ReadGrayImage(images_dir + "/" + name0);
      gray1 = ReadGrayImage(images_dir + "/" + name1);
    } catch (const Error& e) {
      notes.push_back(std::string("no match picture for ") + name0 + " - " + name1 + ": " + e.what());
      continue;
    }
    const std::vector<Eigen::Vector2d> xy0 = KeypointPixels(db, image0->image_id),
                                       xy1 = KeypointPixels(db, image1->image_id);
    const std::string what = database_path + ": pair " + name0 + " " + name1;
    std::vector<PictureMatch> raw, inliers;
    if (const auto m = db.ReadMatches(image0->image_id, image1->image_id)) {
      for (const auto& [a, b] : *m) raw.push_back({static_cast<int>(a), static_cast<int>(b), kRawMatchColor});
    }
    if (const auto g = db.ReadTwoViewGeometry(image0->image_id, image1->image_id)) {
      for (const auto& [a, b] : g->inlier_matches)
        inliers.push_back({static_cast<int>(a), static_cast<int>(b), kInlierColor});
    }
    nlohmann::json entry = {
        {"name0", name0}, {"name1", name1}, {"why", why}, {"raw_matches", p->raw_matches}, {"inliers", p->inliers}};
    entry["raw_picture"] =
        JpegDataUri(DrawMatchPicture(gray0, gray1, xy0, xy1, raw, what), limits.picture_long_side, limits.jpeg_quality);
    if (!inliers.empty()) {
      entry["verified_picture"] = JpegDataUri(DrawMatchPicture(gray0, gray1, xy0, xy1, inliers, what),
                                              limits.picture_long_side, limits.jpeg_quality);
    }
    pictures.push_back(entry);
  }
  return pictures;
}

std::vector<std::string> MakeThumbnails(const std::vector<std::string>& names, const std::string& images_dir,
                                        const ReportLimits& limits) {
  std::vector<std::string> thumbnails(names.size());
  for (size_t i = 0; i < std::min(names.size(), limits.max_thumbnails); ++i) {
    const cv::Mat image = ReadColorForSize(images_dir + "/" + names[i], limits.thumbnail_long_side);
    if (!image.empty()) thumbnails[i] = JpegDataUri(image, limits.thumbnail_long_side, limits.jpeg_quality);
  }
  return thumbnails;
}

}  // namespace sceneglue
