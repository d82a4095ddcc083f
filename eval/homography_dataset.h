// Image pairs with ground-truth homographies from the classic layouts:
//   HPatches   1.png ... 6.png + H_1_k          (pairs 1-k)
//   Oxford     img1.png ... + H1tokp            (pairs 1-k)
//   EVD        1/<name>.png, 2/<name>.png, h/<name>.txt
// H maps pixels of the first image to the second (homogeneous; not
// necessarily normalised).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace sceneglue {

struct HomographyPair {
  std::string name0, name1;  // relative to the dataset folder
  cv::Matx33d h;             // normalised so h(2,2) = 1 where possible
};

// Detects the layout; throws Error naming the folder when none fits.
std::vector<HomographyPair> LoadHomographyDataset(const std::string& dir);

// 3 lines x 3 numbers; errors name the file.
cv::Matx33d ReadHomographyFile(const std::string& path);

// Mean distance of the four warped image corners (0,0),(W,0),(W,H),(0,H)
// between an estimated and the ground-truth H, in pixels of image 1.
double MeanCornerError(const cv::Matx33d& estimated, const cv::Matx33d& truth, int width0, int height0);

}  // namespace sceneglue
