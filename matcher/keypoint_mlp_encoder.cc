#include "matcher/keypoint_mlp_encoder.h"

namespace sceneglue {
namespace {
constexpr int64_t kKeypointInputs = 3;  // normalised x, y and the detection score
}

KeypointMlpEncoderImpl::KeypointMlpEncoderImpl(int64_t channels, const std::vector<int>& hidden) {
  encoder_ = torch::nn::Sequential();
  int64_t in = kKeypointInputs;
  for (int width : hidden) {
    encoder_->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(in, width, 1)));
    encoder_->push_back(torch::nn::BatchNorm1d(width));
    encoder_->push_back(torch::nn::ReLU());
    in = width;
  }
  auto last = torch::nn::Conv1d(torch::nn::Conv1dOptions(in, channels, 1));
  // Zero bias: at initialisation the encoding is centred on the descriptor.
  torch::nn::init::constant_(last->bias, 0.0);
  encoder_->push_back(last);
  register_module("encoder", encoder_);
}

torch::Tensor KeypointMlpEncoderImpl::forward(const torch::Tensor& descriptors,
                                              const torch::Tensor& keypoints_with_score) {
  return descriptors + encoder_->forward(keypoints_with_score);
}

}  // namespace sceneglue
