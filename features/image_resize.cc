#include "features/image_resize.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace sceneglue {

ResizedImage ResizeForExtraction(const cv::Mat& image, int resize_max, bool resize_force) {
  ResizedImage out;
  out.image = image;
  const int long_side = std::max(image.cols, image.rows);
  if (resize_max <= 0 || (long_side <= resize_max && !resize_force) || long_side == resize_max) return out;
  const double factor = static_cast<double>(resize_max) / long_side;
  const cv::Size size(std::max(1, static_cast<int>(std::lround(image.cols * factor))),
                      std::max(1, static_cast<int>(std::lround(image.rows * factor))));
  cv::resize(image, out.image, size, 0, 0, factor < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  out.scale_x = static_cast<double>(image.cols) / out.image.cols;
  out.scale_y = static_cast<double>(image.rows) / out.image.rows;
  return out;
}

void MapKeypointsToOriginal(const ResizedImage& resized, std::vector<float>* keypoints) {
  for (size_t i = 0; i + 1 < keypoints->size(); i += 2) {
    (*keypoints)[i] = static_cast<float>(((*keypoints)[i] + 0.5) * resized.scale_x - 0.5);
    (*keypoints)[i + 1] = static_cast<float>(((*keypoints)[i + 1] + 0.5) * resized.scale_y - 0.5);
  }
}

}  // namespace sceneglue
