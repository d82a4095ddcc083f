#include "matcher/superpoint_extractor.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "features/image_resize.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/state_dict_io.h"
#include "util/error.h"

namespace sceneglue {
namespace {
constexpr int kCell = 8;  // SuperPoint needs image sizes divisible by 8
}

void SuperPointExtractorOptions::Check() const {
  SG_CHECK(!weights_path.empty(),
           "superpoint_ms: no weights given (use --weights); the project ships no SuperPoint weights");
  SG_CHECK(max_keypoints == -1 || max_keypoints > 0, "superpoint_ms: max_keypoints must be -1 or > 0");
  SG_CHECK(resize_max >= 0, "superpoint_ms: resize_max must be >= 0");
}

struct SuperPointExtractor::Impl {
  SuperPointMS model{nullptr};
  SuperPointExtractorOptions options;
};

SuperPointExtractor::SuperPointExtractor(const SuperPointExtractorOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
  const SafetensorsFile file = SafetensorsFile::Read(options.weights_path);
  SuperPointConfig config;
  if (file.Metadata().count("config")) config = SuperPointConfig::FromJson(file.MetadataValue("config"), file.Source());
  config.max_keypoints = options.max_keypoints;
  if (options.keypoint_threshold >= 0) config.keypoint_threshold = options.keypoint_threshold;
  if (options.nms_radius >= 0) config.nms_radius = options.nms_radius;
  impl_->model = SuperPointMS(config);
  LoadStateDictStrict(*impl_->model, file);
  impl_->model->eval();
}

SuperPointExtractor::~SuperPointExtractor() = default;

std::string SuperPointExtractor::OptionsJson() const {
  return nlohmann::ordered_json{{"weights", impl_->options.weights_path},
                                {"resize_max", impl_->options.resize_max},
                                {"resize_force", impl_->options.resize_force},
                                {"model", nlohmann::json::parse(impl_->model->Config().ToJson())}}
      .dump();
}

ImageFeatures SuperPointExtractor::Extract(const cv::Mat& image) const {
  SG_CHECK(!image.empty() && image.type() == CV_8UC1, "superpoint_ms: expected a non-empty 8-bit grayscale image");
  const ResizedImage resized = ResizeForExtraction(image, impl_->options.resize_max, impl_->options.resize_force);
  // Crop to a multiple of 8 (bottom/right): keeps the pixel grid, so no remap is needed.
  const int width = resized.image.cols / kCell * kCell, height = resized.image.rows / kCell * kCell;
  SG_CHECK(width > 0 && height > 0, "superpoint_ms: image too small (", image.cols, "x", image.rows, ")");
  cv::Mat cropped = resized.image(cv::Rect(0, 0, width, height)).clone();
  torch::NoGradGuard no_grad;
  const torch::Tensor input =
      torch::from_blob(cropped.data, {1, 1, height, width}, torch::kUInt8).to(torch::kFloat32).div(255.0);
  const SuperPointFeatures out = impl_->model->forward(input).at(0);
  ImageFeatures f;
  const int64_t n = out.keypoints.size(0);
  const torch::Tensor keypoints = out.keypoints.contiguous();
  const torch::Tensor scores = out.scores.contiguous();
  const torch::Tensor descriptors = out.descriptors.t().contiguous();  // [N x D]
  f.keypoints.assign(keypoints.data_ptr<float>(), keypoints.data_ptr<float>() + 2 * n);
  f.scores.assign(scores.data_ptr<float>(), scores.data_ptr<float>() + n);
  f.descriptor_dim = static_cast<int>(descriptors.size(1));
  f.descriptors.assign(descriptors.data_ptr<float>(), descriptors.data_ptr<float>() + descriptors.numel());
  f.width = image.cols;
  f.height = image.rows;
  MapKeypointsToOriginal(resized, &f.keypoints);
  return f;
}

}  // namespace sceneglue
