// SIFT / RootSIFT keypoints and descriptors through OpenCV.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "features/feature_extractor.h"

namespace sceneglue {

// SIFT descriptor length.
inline constexpr int kSiftDescriptorDim = 128;

struct SiftOptions {
  int max_keypoints = 4096;   // strongest by detector response; -1 keeps all
  bool root_sift = true;      // Hellinger-normalised descriptors (L1, sqrt), unit L2
  int resize_max = 1600;      // long side limit in pixels; 0 disables resizing
  bool resize_force = false;  // also upscale images smaller than resize_max
  int n_octave_layers = 3;    // OpenCV / Lowe defaults below
  double contrast_threshold = 0.04;
  double edge_threshold = 10.0;
  double sigma = 1.6;

  void Check() const;
};

class SiftExtractor : public FeatureExtractor {
 public:
  explicit SiftExtractor(const SiftOptions& options);

  // `image`: 8-bit grayscale or BGR of any size. Keypoints come back in the
  // pixel frame of `image` (centres at integers), whatever resizing happened.
  // Scores are responses divided by the image's largest response, in (0, 1].
  ImageFeatures Extract(const cv::Mat& image) const override;
  std::string Name() const override { return "sift"; }
  std::string OptionsJson() const override;

  // Exactly `count` keypoints: the strongest detections, topped up with
  // uniformly random positions (descriptors computed there, at the median
  // detected scale, orientation 0) when fewer are found, as the paper does
  // for training. Random keypoints get score `fill_score`.
  ImageFeatures ExtractExactly(const cv::Mat& image, int count, uint64_t seed, float fill_score = 0.05f) const;
  // The top-up alone: `features` (of this image, in its pixel frame) followed
  // by random keypoints up to `count`; unchanged when it has that many.
  ImageFeatures TopUpWithRandomKeypoints(const cv::Mat& image, ImageFeatures features, int count, uint64_t seed,
                                         float fill_score = 0.05f) const;

  // Multi-scale descriptors (our SIFT adaptation of the paper's multi-
  // resolution fusion): for every keypoint, SIFT descriptors of the same
  // position and orientation at `factors` x its detected size, concatenated
  // [N x (128 * factors.size())]; block s belongs to factors[s]. A factor of 1
  // keeps the extracted descriptor. `features` must come from this image.
  ImageFeatures DescribeAtScales(const cv::Mat& image, const ImageFeatures& features,
                                 const std::vector<double>& factors) const;

  const SiftOptions& Options() const { return options_; }

 private:
  SiftOptions options_;
};

// Reads an image as 8-bit grayscale (any bit depth / channel count OpenCV
// reads). EXIF orientation is ignored by default, as COLMAP and HLoc do, so
// keypoints live in the stored pixel grid; `apply_exif_orientation` rotates
// the image as a viewer would. Throws Error naming the path.
cv::Mat ReadGrayImage(const std::string& path, bool apply_exif_orientation = false);

}  // namespace sceneglue
