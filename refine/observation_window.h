// The part of one image that the refinement of one observation can read: a
// window of the 8-bit image around the keypoint, cut when the image is
// loaded, so that the images need not stay in memory while their tracks wait
// for their other images (issue #27: memory and time per image independent of
// the number of images). Blurring the window gives, inside its interior, the
// same values as blurring the whole image: the window carries a margin for
// the blur kernel and the bicubic interpolant's support.
#pragma once

#include <opencv2/core.hpp>

#include "refine/bicubic_interpolant.h"

namespace sceneglue {

// A window of an 8-bit gray image: rows [row0, row0 + gray.rows), columns
// [col0, col0 + gray.cols) of an image of image_size.
struct ObservationWindow {
  cv::Mat gray;
  int row0 = 0, col0 = 0;
  cv::Size image_size;
  size_t Bytes() const { return gray.total(); }
};

// The window of `image` (CV_8UC1) centred at `centre` (pixel centres at
// integers) that covers every sample within `radius` px of it after a blur of
// sigma <= max_sigma; clipped to the image.
ObservationWindow CutObservationWindow(const cv::Mat& image, double centre_x, double centre_y, double radius,
                                       double max_sigma);

// The window's intensities in [0, 1], blurred by sigma (0: none), with a
// bicubic interpolant addressed in whole-image coordinates (row, column).
class BlurredWindow {
 public:
  BlurredWindow(const ObservationWindow& window, double sigma);
  const BicubicInterpolant& Interpolator() const { return interpolant_; }
  const cv::Size& ImageSize() const { return image_size_; }

 private:
  cv::Mat values_;
  cv::Size image_size_;
  BicubicInterpolant interpolant_;  // over values_
};

}  // namespace sceneglue
