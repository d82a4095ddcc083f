// Resizing before extraction, and the one place that maps keypoints back to
// the original image: x_orig = (x + 0.5) * s - 0.5 (pixel centres at integers).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace sceneglue {

struct ResizedImage {
  cv::Mat image;
  double scale_x = 1.0;  // original width / resized width
  double scale_y = 1.0;
};

// Resizes so that the long side is `resize_max` when it is longer (or always,
// with `resize_force`); 0 disables. INTER_AREA when shrinking.
ResizedImage ResizeForExtraction(const cv::Mat& image, int resize_max, bool resize_force);

// In place on [N x 2] (x, y) keypoints found in the resized image.
void MapKeypointsToOriginal(const ResizedImage& resized, std::vector<float>* keypoints);

}  // namespace sceneglue
