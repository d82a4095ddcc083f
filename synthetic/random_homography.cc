#include "synthetic/random_homography.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "util/error.h"

namespace sceneglue {

void HomographySamplerOptions::Check() const {
  SG_CHECK(max_rotation_deg >= 0 && max_rotation_deg <= 180,
           "homography sampler: max_rotation_deg must lie in [0, 180]");
  SG_CHECK(min_rotation_deg >= 0 && min_rotation_deg <= max_rotation_deg,
           "homography sampler: min_rotation_deg must lie in [0, max_rotation_deg]");
  SG_CHECK(min_scale > 0 && min_scale <= max_scale, "homography sampler: need 0 < min_scale <= max_scale, got ",
           min_scale, " and ", max_scale);
  SG_CHECK(max_perspective >= 0 && max_perspective < 0.5, "homography sampler: max_perspective must lie in [0, 0.5)");
  SG_CHECK(max_translation >= 0 && max_translation < 1, "homography sampler: max_translation must lie in [0, 1)");
}

cv::Matx33d SampleHomography(const HomographySamplerOptions& options, int width, int height, std::mt19937_64& rng) {
  options.Check();
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double w = width, h = height;
  const cv::Point2d center(w / 2.0, h / 2.0);
  const double u = unit(rng);
  const double magnitude_deg =
      options.min_rotation_deg > 0
          ? options.min_rotation_deg + std::abs(u) * (options.max_rotation_deg - options.min_rotation_deg)
          : std::abs(u) * options.max_rotation_deg;
  const double angle = (u < 0 ? -magnitude_deg : magnitude_deg) * CV_PI / 180.0;
  const double scale = std::exp(std::log(options.min_scale) +
                                (unit(rng) + 1.0) / 2.0 * (std::log(options.max_scale) - std::log(options.min_scale)));
  const cv::Point2d shift(unit(rng) * options.max_translation * w, unit(rng) * options.max_translation * h);

  const cv::Point2f src[4] = {{0.f, 0.f},
                              {static_cast<float>(w - 1), 0.f},
                              {static_cast<float>(w - 1), static_cast<float>(h - 1)},
                              {0.f, static_cast<float>(h - 1)}};
  cv::Point2f dst[4];
  for (int i = 0; i < 4; ++i) {
    // Perspective: jitter each corner, then rotate / scale about the centre and shift.
    const cv::Point2d jittered(src[i].x + unit(rng) * options.max_perspective * w,
                               src[i].y + unit(rng) * options.max_perspective * h);
    const cv::Point2d d = jittered - center;
    const cv::Point2d rotated(std::cos(angle) * d.x - std::sin(angle) * d.y,
                              std::sin(angle) * d.x + std::cos(angle) * d.y);
    const cv::Point2d out = center + scale * rotated + shift;
    dst[i] = cv::Point2f(static_cast<float>(out.x), static_cast<float>(out.y));
  }
  const cv::Mat hm = cv::getPerspectiveTransform(src, dst);
  cv::Matx33d result;
  hm.convertTo(cv::Mat(3, 3, CV_64F, result.val), CV_64F);
  return result * (1.0 / result(2, 2));
}

cv::Point2d ApplyHomography(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

cv::Mat WarpImage(const cv::Mat& image0, const cv::Matx33d& h, int width, int height) {
  cv::Mat warped;
  cv::warpPerspective(image0, warped, cv::Mat(h), cv::Size(width, height), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  return warped;
}

}  // namespace sceneglue
