// Multi-scale SuperPoint as a FeatureExtractor (torch-free header).
#pragma once

#include <memory>
#include <string>

#include "features/feature_extractor.h"

namespace sceneglue {

struct SuperPointExtractorOptions {
  std::string weights_path;  // required: no SuperPoint weights ship with the project
  int max_keypoints = 4096;  // overrides the weights' config; -1 keeps all
  int resize_max = 1024;     // HLoc superpoint_aachen; 0 disables
  bool resize_force = false;
  double keypoint_threshold = -1;  // < 0: the weights' config value
  int nms_radius = -1;             // < 0: the weights' config value

  void Check() const;
};

class SuperPointExtractor : public FeatureExtractor {
 public:
  explicit SuperPointExtractor(const SuperPointExtractorOptions& options);
  ~SuperPointExtractor() override;
  ImageFeatures Extract(const cv::Mat& image) const override;
  std::string Name() const override { return "superpoint_ms"; }
  std::string OptionsJson() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sceneglue
