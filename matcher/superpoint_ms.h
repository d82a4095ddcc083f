// Multi-scale SuperPoint (official `superpoint.py` of SceneGlue): the
// SuperPoint encoder and detector, with descriptors sampled at 1, 1/2, 1/4
// and 1/8 resolution and fused by lin0/lin1/lin2/merge. Parameter names equal
// the official state_dict keys.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "matcher/torch_utils.h"

namespace sceneglue {

struct SuperPointConfig {
  int descriptor_dim = 256;
  int nms_radius = 4;
  double keypoint_threshold = 0.005;
  int max_keypoints = -1;  // -1: keep all
  int remove_borders = 4;
  // The official code passes align_corners=True only under torch 1.8-era
  // versions (its environment); later torch silently uses False. True is the
  // behaviour of the official environment.
  bool align_corners = true;

  void Check() const;
  // Official keys plus our `align_corners`; unknown keys are an error.
  static SuperPointConfig FromJson(const std::string& json_text, const std::string& source);
  std::string ToJson() const;
};

struct SuperPointFeatures {
  torch::Tensor keypoints;    // [K x 2] float32 (x, y) pixels
  torch::Tensor scores;       // [K]
  torch::Tensor descriptors;  // [D x K] fused, not re-normalised
};

class SuperPointMSImpl : public torch::nn::Module {
 public:
  explicit SuperPointMSImpl(const SuperPointConfig& config);

  // Dense maps of one batch of grayscale images [B x 1 x H x W] in [0, 1].
  struct DenseMaps {
    torch::Tensor feat_s1;      // [B x 64 x H x W]
    torch::Tensor feat_s2;      // [B x 64 x H/2 x W/2]
    torch::Tensor feat_s4;      // [B x 128 x H/4 x W/4]
    torch::Tensor descriptors;  // [B x 256 x H/8 x W/8], L2-normalised
    torch::Tensor scores;       // [B x H x W] keypoint probability before NMS
  };
  DenseMaps Encode(const torch::Tensor& image);

  // The per-scale samples and their fusion at the keypoints [K x 2] of image b.
  struct Description {
    torch::Tensor sampled[4];  // s = 1, 2, 4, 8: [C_s x K], each L2-normalised
    torch::Tensor linear[3];   // lin0(s1), lin1(s2), lin2(s4)
    torch::Tensor fused;       // [D x K] merge(cat[lin0, lin1, lin2, s8]), not re-normalised
  };
  Description Describe(const DenseMaps& maps, int64_t b, const torch::Tensor& keypoints);

  // Detection + description, one result per batch element.
  std::vector<SuperPointFeatures> forward(const torch::Tensor& image, const Recorder& recorder = {});

  const SuperPointConfig& Config() const { return config_; }

 private:
  SuperPointConfig config_;
  torch::nn::Conv2d conv1a_{nullptr}, conv1b_{nullptr}, conv2a_{nullptr}, conv2b_{nullptr};
  torch::nn::Conv2d conv3a_{nullptr}, conv3b_{nullptr}, conv4a_{nullptr}, conv4b_{nullptr};
  torch::nn::Conv2d convPa_{nullptr}, convPb_{nullptr}, convDa_{nullptr}, convDb_{nullptr};
  torch::nn::Conv1d lin0_{nullptr}, lin1_{nullptr}, lin2_{nullptr}, merge_{nullptr};
};
TORCH_MODULE(SuperPointMS);

// Non-maximum suppression of a score map [B x H x W] (radius r): a 7x7 (2r+1)
// max-pool equality test plus two suppression rounds, as SuperPoint does.
torch::Tensor SimpleNms(const torch::Tensor& scores, int64_t radius);

// Bilinear sampling of a [C x h x w] map scaled by `stride` from image pixels,
// then L2-normalisation per keypoint: keypoints [K x 2] -> [C x K].
torch::Tensor SampleDescriptors(const torch::Tensor& feature_map, const torch::Tensor& keypoints, int64_t stride,
                                bool align_corners);

}  // namespace sceneglue
