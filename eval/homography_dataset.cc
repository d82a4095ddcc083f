#include "eval/homography_dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "synthetic/random_homography.h"
#include "util/error.h"

namespace sceneglue {
namespace fs = std::filesystem;

cv::Matx33d ReadHomographyFile(const std::string& path) {
  std::ifstream in(path);
  SG_CHECK(in.is_open(), path, ": cannot open the homography file");
  cv::Matx33d h;
  for (int i = 0; i < 9; ++i) SG_CHECK(static_cast<bool>(in >> h.val[i]), path, ": expected 9 numbers (3 x 3)");
  if (std::abs(h(2, 2)) > 1e-12) h *= 1.0 / h(2, 2);
  return h;
}

std::vector<HomographyPair> LoadHomographyDataset(const std::string& dir) {
  SG_CHECK(fs::is_directory(dir), dir, ": dataset folder not found");
  std::vector<HomographyPair> pairs;
  if (fs::exists(fs::path(dir) / "H_1_2")) {
    for (int k = 2; fs::exists(fs::path(dir) / ("H_1_" + std::to_string(k))); ++k) {
      pairs.push_back({"1.png", std::to_string(k) + ".png",
                       ReadHomographyFile((fs::path(dir) / ("H_1_" + std::to_string(k))).string())});
    }
  } else if (fs::exists(fs::path(dir) / "H1to2p")) {
    for (int k = 2; fs::exists(fs::path(dir) / ("H1to" + std::to_string(k) + "p")); ++k) {
      pairs.push_back({"img1.png", "img" + std::to_string(k) + ".png",
                       ReadHomographyFile((fs::path(dir) / ("H1to" + std::to_string(k) + "p")).string())});
    }
  } else if (fs::is_directory(fs::path(dir) / "h")) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(fs::path(dir) / "h")) {
      if (entry.path().extension() == ".txt") names.push_back(entry.path().stem().string());
    }
    std::sort(names.begin(), names.end());
    for (const std::string& name : names) {
      pairs.push_back({"1/" + name + ".png", "2/" + name + ".png",
                       ReadHomographyFile((fs::path(dir) / "h" / (name + ".txt")).string())});
    }
  }
  SG_CHECK(!pairs.empty(), dir, ": no known homography layout (HPatches H_1_k, Oxford H1tokp, or EVD 1/ 2/ h/)");
  for (const auto& p : pairs) {
    SG_CHECK(fs::exists(fs::path(dir) / p.name0) && fs::exists(fs::path(dir) / p.name1), dir, ": images ", p.name0,
             " / ", p.name1, " of a homography pair are missing");
  }
  return pairs;
}

double MeanCornerError(const cv::Matx33d& estimated, const cv::Matx33d& truth, int width0, int height0) {
  const cv::Point2d corners[4] = {{0, 0}, {double(width0), 0}, {double(width0), double(height0)}, {0, double(height0)}};
  double total = 0;
  for (const auto& c : corners) {
    const cv::Point2d a = ApplyHomography(estimated, c), b = ApplyHomography(truth, c);
    total += std::hypot(a.x - b.x, a.y - b.y);
  }
  return total / 4.0;
}

}  // namespace sceneglue
