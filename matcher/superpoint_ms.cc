#include "matcher/superpoint_ms.h"

#include <nlohmann/json.hpp>

#include "util/error.h"

namespace sceneglue {
namespace {

constexpr int64_t kCellSize = 8;  // the detector predicts one 8x8 cell per feature pixel
constexpr int64_t kNmsRounds = 2;
constexpr double kNormEps = 1e-12;
// Channel widths of the SuperPoint v1 encoder; the fusion `merge` takes
// 64 + 64 + 128 + 256 = 512 channels whatever descriptor_dim is.
constexpr int64_t kC1 = 64, kC2 = 64, kC3 = 128, kC4 = 128, kC5 = 256;

torch::nn::Conv2d Conv3x3(int64_t in, int64_t out) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(1).padding(1));
}
torch::nn::Conv2d Conv1x1(int64_t in, int64_t out) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 1).stride(1).padding(0));
}

torch::Tensor MaxPool(const torch::Tensor& x, int64_t radius) {
  return torch::max_pool2d(x, {radius * 2 + 1, radius * 2 + 1}, {1, 1}, {radius, radius});
}

}  // namespace

void SuperPointConfig::Check() const {
  SG_CHECK(descriptor_dim > 0, "superpoint config: descriptor_dim must be > 0");
  SG_CHECK(nms_radius >= 0, "superpoint config: nms_radius must be >= 0, got ", nms_radius);
  SG_CHECK(keypoint_threshold >= 0.0 && keypoint_threshold <= 1.0,
           "superpoint config: keypoint_threshold must lie in [0, 1], got ", keypoint_threshold);
  SG_CHECK(max_keypoints == -1 || max_keypoints > 0, "superpoint config: max_keypoints must be -1 (all) or > 0, got ",
           max_keypoints);
  SG_CHECK(remove_borders >= 0, "superpoint config: remove_borders must be >= 0");
}

SuperPointConfig SuperPointConfig::FromJson(const std::string& json_text, const std::string& source) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    SG_THROW(source, ": the SuperPoint config is not valid JSON: ", e.what());
  }
  SG_CHECK(json.is_object(), source, ": the SuperPoint config is not a JSON object");
  SuperPointConfig config;
  try {
    for (auto it = json.begin(); it != json.end(); ++it) {
      const std::string& key = it.key();
      if (key == "descriptor_dim")
        config.descriptor_dim = it->get<int>();
      else if (key == "nms_radius")
        config.nms_radius = it->get<int>();
      else if (key == "keypoint_threshold")
        config.keypoint_threshold = it->get<double>();
      else if (key == "max_keypoints")
        config.max_keypoints = it->get<int>();
      else if (key == "remove_borders")
        config.remove_borders = it->get<int>();
      else if (key == "align_corners")
        config.align_corners = it->get<bool>();
      else
        SG_THROW(source, ": unknown SuperPoint config key '", key, "'");
    }
  } catch (const nlohmann::json::exception& e) {
    SG_THROW(source, ": a SuperPoint config value has the wrong type: ", e.what());
  }
  try {
    config.Check();
  } catch (const Error& e) {
    SG_THROW(source, ": ", e.what());
  }
  return config;
}

std::string SuperPointConfig::ToJson() const {
  return nlohmann::ordered_json{{"descriptor_dim", descriptor_dim}, {"keypoint_threshold", keypoint_threshold},
                                {"max_keypoints", max_keypoints},   {"nms_radius", nms_radius},
                                {"remove_borders", remove_borders}, {"align_corners", align_corners}}
      .dump();
}

torch::Tensor SimpleNms(const torch::Tensor& scores, int64_t radius) {
  const torch::Tensor zeros = torch::zeros_like(scores);
  torch::Tensor max_mask = scores == MaxPool(scores, radius);
  for (int64_t round = 0; round < kNmsRounds; ++round) {
    const torch::Tensor suppressed = MaxPool(max_mask.to(scores.dtype()), radius) > 0;
    const torch::Tensor remaining = torch::where(suppressed, zeros, scores);
    const torch::Tensor new_max = remaining == MaxPool(remaining, radius);
    max_mask = max_mask | (new_max & suppressed.logical_not());
  }
  return torch::where(max_mask, scores, zeros);
}

torch::Tensor SampleDescriptors(const torch::Tensor& feature_map, const torch::Tensor& keypoints, int64_t stride,
                                bool align_corners) {
  const int64_t channels = feature_map.size(0);
  const int64_t h = feature_map.size(1);
  const int64_t w = feature_map.size(2);
  const double s = static_cast<double>(stride);
  const torch::Tensor extent =
      torch::tensor({static_cast<float>(w * s - 1), static_cast<float>(h * s - 1)}, keypoints.options());
  torch::Tensor grid = (keypoints - s / 2 + 0.5) / extent;  // [K x 2]
  grid = grid * 2 - 1;
  const torch::Tensor sampled =
      torch::nn::functional::grid_sample(feature_map.unsqueeze(0), grid.view({1, 1, -1, 2}),
                                         torch::nn::functional::GridSampleFuncOptions()
                                             .mode(torch::kBilinear)
                                             .padding_mode(torch::kZeros)
                                             .align_corners(align_corners));  // [1 x C x 1 x K]
  return torch::nn::functional::normalize(sampled.reshape({1, channels, -1}),
                                          torch::nn::functional::NormalizeFuncOptions().p(2).dim(1).eps(kNormEps))[0];
}

SuperPointMSImpl::SuperPointMSImpl(const SuperPointConfig& config) : config_(config) {
  config_.Check();
  conv1a_ = register_module("conv1a", Conv3x3(1, kC1));
  conv1b_ = register_module("conv1b", Conv3x3(kC1, kC1));
  conv2a_ = register_module("conv2a", Conv3x3(kC1, kC2));
  conv2b_ = register_module("conv2b", Conv3x3(kC2, kC2));
  conv3a_ = register_module("conv3a", Conv3x3(kC2, kC3));
  conv3b_ = register_module("conv3b", Conv3x3(kC3, kC3));
  conv4a_ = register_module("conv4a", Conv3x3(kC3, kC4));
  conv4b_ = register_module("conv4b", Conv3x3(kC4, kC4));
  convPa_ = register_module("convPa", Conv3x3(kC4, kC5));
  convPb_ = register_module("convPb", Conv1x1(kC5, kCellSize * kCellSize + 1));
  convDa_ = register_module("convDa", Conv3x3(kC4, kC5));
  convDb_ = register_module("convDb", Conv1x1(kC5, config.descriptor_dim));
  lin2_ = register_module("lin2", torch::nn::Conv1d(torch::nn::Conv1dOptions(kC3, kC3, 1)));
  lin1_ = register_module("lin1", torch::nn::Conv1d(torch::nn::Conv1dOptions(kC2, kC2, 1)));
  lin0_ = register_module("lin0", torch::nn::Conv1d(torch::nn::Conv1dOptions(kC1, kC1, 1)));
  merge_ = register_module(
      "merge", torch::nn::Conv1d(torch::nn::Conv1dOptions(kC1 + kC2 + kC3 + kC5, config.descriptor_dim, 1)));
}

SuperPointMSImpl::DenseMaps SuperPointMSImpl::Encode(const torch::Tensor& image) {
  SG_CHECK(image.dim() == 4 && image.size(1) == 1, "superpoint input must be [B x 1 x H x W], got ", image.sizes());
  DenseMaps maps;
  torch::Tensor x = torch::relu(conv1a_->forward(image));
  x = torch::relu(conv1b_->forward(x));
  maps.feat_s1 = x;
  x = torch::max_pool2d(x, 2, 2);
  x = torch::relu(conv2a_->forward(x));
  x = torch::relu(conv2b_->forward(x));
  maps.feat_s2 = x;
  x = torch::max_pool2d(x, 2, 2);
  x = torch::relu(conv3a_->forward(x));
  x = torch::relu(conv3b_->forward(x));
  maps.feat_s4 = x;
  x = torch::max_pool2d(x, 2, 2);
  x = torch::relu(conv4a_->forward(x));
  x = torch::relu(conv4b_->forward(x));  // [B x 128 x H/8 x W/8]

  // Detector: 65-way softmax per cell, dustbin dropped, cells unfolded to pixels.
  const torch::Tensor logits = convPb_->forward(torch::relu(convPa_->forward(x)));
  const torch::Tensor probabilities = torch::softmax(logits, 1).slice(1, 0, kCellSize * kCellSize);
  const int64_t b = probabilities.size(0), h = probabilities.size(2), w = probabilities.size(3);
  maps.scores = probabilities.permute({0, 2, 3, 1})
                    .reshape({b, h, w, kCellSize, kCellSize})
                    .permute({0, 1, 3, 2, 4})
                    .reshape({b, h * kCellSize, w * kCellSize});

  const torch::Tensor descriptors = convDb_->forward(torch::relu(convDa_->forward(x)));
  maps.descriptors =
      torch::nn::functional::normalize(descriptors, torch::nn::functional::NormalizeFuncOptions().p(2).dim(1));
  return maps;
}

SuperPointMSImpl::Description SuperPointMSImpl::Describe(const DenseMaps& maps, int64_t b,
                                                         const torch::Tensor& keypoints) {
  const bool ac = config_.align_corners;
  Description out;
  out.sampled[0] = SampleDescriptors(maps.feat_s1[b], keypoints, 1, ac);
  out.sampled[1] = SampleDescriptors(maps.feat_s2[b], keypoints, 2, ac);
  out.sampled[2] = SampleDescriptors(maps.feat_s4[b], keypoints, 4, ac);
  out.sampled[3] = SampleDescriptors(maps.descriptors[b], keypoints, 8, ac);
  out.linear[0] = lin0_->forward(out.sampled[0].unsqueeze(0))[0];
  out.linear[1] = lin1_->forward(out.sampled[1].unsqueeze(0))[0];
  out.linear[2] = lin2_->forward(out.sampled[2].unsqueeze(0))[0];
  // Fine to coarse; the 1/8 samples enter without a linear layer.
  out.fused =
      merge_->forward(torch::cat({out.linear[0], out.linear[1], out.linear[2], out.sampled[3]}, 0).unsqueeze(0))[0];
  return out;
}

std::vector<SuperPointFeatures> SuperPointMSImpl::forward(const torch::Tensor& image, const Recorder& recorder) {
  const DenseMaps maps = Encode(image);
  const torch::Tensor nms_scores = SimpleNms(maps.scores, config_.nms_radius);
  const int64_t height = maps.scores.size(1);
  const int64_t width = maps.scores.size(2);
  const int64_t border = config_.remove_borders;
  std::vector<SuperPointFeatures> out;
  for (int64_t b = 0; b < image.size(0); ++b) {
    const std::string index = std::to_string(b);
    recorder.Record("dense_scores" + index, maps.scores.slice(0, b, b + 1));
    recorder.Record("dense_scores_nms" + index, nms_scores.slice(0, b, b + 1));
    // Candidates in row-major (y, x) order, as nonzero() returns them.
    const torch::Tensor map = nms_scores[b];
    torch::Tensor yx = torch::nonzero(map > config_.keypoint_threshold);  // [K x 2]
    torch::Tensor scores = map.index({yx.select(1, 0), yx.select(1, 1)});
    const torch::Tensor y = yx.select(1, 0), x = yx.select(1, 1);
    const torch::Tensor keep = (y >= border) & (y < height - border) & (x >= border) & (x < width - border);
    yx = yx.index({keep});
    scores = scores.index({keep});
    if (config_.max_keypoints > 0 && scores.size(0) > config_.max_keypoints) {
      const auto [top, indices] = torch::topk(scores, config_.max_keypoints, 0);
      yx = yx.index({indices});
      scores = top;
    }
    SuperPointFeatures features;
    features.keypoints = yx.flip({1}).to(torch::kFloat32);
    features.scores = scores;
    features.descriptors = Describe(maps, b, features.keypoints).fused;
    out.push_back(std::move(features));
  }
  return out;
}

}  // namespace sceneglue
