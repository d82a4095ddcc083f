#include "refine/observation_window.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace sceneglue {
namespace {

// OpenCV's Gaussian kernel for a float image reaches round(4 sigma) px
// (getGaussianKernel's default size); the bicubic interpolant reads 2 px
// beyond a sample.
constexpr double kBlurRadiusPerSigma = 4.0;
constexpr int kInterpolantSupportPx = 2;

}  // namespace

ObservationWindow CutObservationWindow(const cv::Mat& image, double centre_x, double centre_y, double radius,
                                       double max_sigma) {
  SG_CHECK(image.type() == CV_8UC1 && !image.empty(), "refine: observation windows need an 8-bit gray image");
  SG_CHECK(radius >= 0 && max_sigma >= 0, "refine: window radius ", radius, " sigma ", max_sigma);
  const int reach = static_cast<int>(std::ceil(radius + kBlurRadiusPerSigma * max_sigma)) + kInterpolantSupportPx + 1;
  const int x0 = std::clamp(static_cast<int>(std::floor(centre_x)) - reach, 0, image.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(centre_y)) - reach, 0, image.rows - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(centre_x)) + reach + 1, x0 + 1, image.cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(centre_y)) + reach + 1, y0 + 1, image.rows);
  ObservationWindow w;
  w.gray = image(cv::Range(y0, y1), cv::Range(x0, x1)).clone();
  w.row0 = y0;
  w.col0 = x0;
  w.image_size = image.size();
  return w;
}

BlurredWindow::BlurredWindow(const ObservationWindow& window, double sigma) : image_size_(window.image_size) {
  SG_CHECK(!window.gray.empty() && window.gray.type() == CV_8UC1, "refine: empty observation window");
  window.gray.convertTo(values_, CV_32F, 1.0 / 255.0);
  // Where the window meets the image's edge, the border rule is the whole
  // image's (OpenCV's default, reflect-101); elsewhere the margin hides it.
  if (sigma > 0) cv::GaussianBlur(values_, values_, cv::Size(0, 0), sigma);
  SG_CHECK(values_.isContinuous(), "refine: the blurred window must be continuous");
  interpolant_ = BicubicInterpolant(values_.ptr<float>(), window.row0, window.col0, values_.rows, values_.cols);
}

}  // namespace sceneglue
