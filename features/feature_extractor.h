// The interface every local-feature extractor implements.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "features/image_features.h"

namespace sceneglue {

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  // `image`: 8-bit grayscale of any size; keypoints come back in its pixel
  // frame (centres at integers) whatever resizing happened inside.
  virtual ImageFeatures Extract(const cv::Mat& image) const = 0;
  // Name and options, stored as attributes in features.h5.
  virtual std::string Name() const = 0;
  virtual std::string OptionsJson() const = 0;
};

}  // namespace sceneglue
