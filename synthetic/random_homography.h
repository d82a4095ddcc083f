// Random homographies for synthetic image pairs, and the helpers to apply them.
//
// Convention: H maps pixel coordinates of image 0 to image 1 (p1 ~ H p0), with
// pixel centres at integers, which is also cv::warpPerspective's convention.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>

namespace sceneglue {

struct HomographySamplerOptions {
  double max_rotation_deg = 25.0;  // in-plane rotation about the image centre
  // > 0: the rotation's magnitude lies in [min, max] (either sign), e.g. 45-180
  // for the rotation sampler's 45-315 deg; 0 keeps the draw of [-max, max].
  double min_rotation_deg = 0.0;
  double min_scale = 0.75;  // isotropic scale range
  double max_scale = 1.25;
  double max_perspective = 0.12;  // corner displacement, fraction of the image size
  double max_translation = 0.10;  // fraction of the image size

  void Check() const;
};

// A homography that keeps the image centre region visible.
cv::Matx33d SampleHomography(const HomographySamplerOptions& options, int width, int height, std::mt19937_64& rng);

cv::Point2d ApplyHomography(const cv::Matx33d& h, const cv::Point2d& p);

// Warps `image0` by H into an image of the given size (bilinear, black border).
cv::Mat WarpImage(const cv::Mat& image0, const cv::Matx33d& h, int width, int height);

}  // namespace sceneglue
