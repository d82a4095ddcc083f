// Pictures of matches and keypoints (what `sceneglue viz` draws), and images
// as JPEG data URIs for the report page. Keypoints in the project's pixel
// convention (top-left pixel centre at (0, 0)).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace sceneglue {

// JET colour of t in [0, 1] (clamped), BGR.
cv::Scalar HeatColor(double t);

struct PictureMatch {
  int index0 = 0, index1 = 0;
  cv::Scalar color;  // BGR
};

// Both images side by side (grey, tops aligned) with a line per match.
// Throws Error naming the pair when an index is out of range.
cv::Mat DrawMatchPicture(const cv::Mat& gray0, const cv::Mat& gray1, const std::vector<Eigen::Vector2d>& keypoints0,
                         const std::vector<Eigen::Vector2d>& keypoints1, const std::vector<PictureMatch>& matches,
                         const std::string& what);

// Resized so the long side is at most `long_side` (never enlarged), JPEG
// encoded, as "data:image/jpeg;base64,...".
std::string JpegDataUri(const cv::Mat& image, int long_side, int quality);

}  // namespace sceneglue
