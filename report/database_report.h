// The report's view of a COLMAP database: per-image keypoints and verified
// pairs, the N x N pair matrix (raw matches and verified inliers), the
// matches / inliers per pair histograms, match pictures of chosen pairs, and
// image thumbnails. The database is only read.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "report/report_page.h"

namespace sceneglue {

struct DatabasePairCount {
  size_t index0 = 0, index1 = 0;  // into DatabaseReport::names
  size_t raw_matches = 0, inliers = 0;
};

struct DatabaseReport {
  std::vector<std::string> names;        // by name
  std::vector<size_t> keypoints;         // per name
  std::vector<size_t> verified_pairs;    // pairs with >= 1 inlier, per name
  std::vector<DatabasePairCount> pairs;  // every pair with a matches or two_view_geometries row
};

// Throws Error naming the database when it cannot be read.
DatabaseReport ReadDatabaseReport(const std::string& database_path);

// {"names", "raw": [[i, j, n]], "verified": [[i, j, n]], num_pairs, num_verified}
// (left out above limits.max_matrix_images: nullptr).
nlohmann::json DescribePairMatrix(const DatabaseReport& report, const ReportLimits& limits);

// Matches and inliers per pair.
nlohmann::json DescribePairHistograms(const DatabaseReport& report);

// Raw vs verified pictures of the pairs most worth a look: the best and the
// weakest verified pairs and the unverified pairs with the most matches.
// Images that cannot be read are skipped (listed in `notes`).
nlohmann::json DescribePairPictures(const std::string& database_path, const DatabaseReport& report,
                                    const std::string& images_dir, const ReportLimits& limits,
                                    std::vector<std::string>& notes);

// A JPEG data URI per name (empty where the image cannot be read), for the
// first limits.max_thumbnails names.
std::vector<std::string> MakeThumbnails(const std::vector<std::string>& names, const std::string& images_dir,
                                        const ReportLimits& limits);

}  // namespace sceneglue
