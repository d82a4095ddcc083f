#include "matcher/wave_position_encoder.h"

#include <algorithm>

namespace sceneglue {
namespace {

// The official normalisation divides by this fraction of the longer side.
constexpr double kKeypointScaleFraction = 0.7;

BatchNormLayer BatchNorm(int64_t channels) { return BatchNormLayer(channels); }

}  // namespace

WavePositionEncoderImpl::WavePositionEncoderImpl(int64_t channels, int64_t x_ratio, int64_t m_ratio) {
  const int64_t c = channels;
  x_proj_ = register_module("x_proj", torch::nn::Sequential(PointwiseConv(c, x_ratio * c), BatchNorm(x_ratio * c),
                                                            torch::nn::ReLU(), PointwiseConv(x_ratio * c, c)));
  theta_proj_ =
      register_module("theta_proj", torch::nn::Sequential(PointwiseConv(3, c / 2), BatchNorm(c / 2), torch::nn::ReLU(),
                                                          PointwiseConv(c / 2, c), BatchNorm(c), torch::nn::ReLU()));
  merge_ = register_module("merge", torch::nn::Sequential(PointwiseConv(2 * c, m_ratio * c), BatchNorm(m_ratio * c),
                                                          torch::nn::ReLU(), PointwiseConv(m_ratio * c, c)));
}

bool WavePositionEncoderImpl::UsesFoldedMaps(const torch::Tensor& descriptors) const {
  return folded_inference_ && !torch::GradMode::is_enabled() && !is_training() && descriptors.device().is_cpu();
}

WavePositionEncoderImpl::Encoding WavePositionEncoderImpl::forward(const torch::Tensor& descriptors,
                                                                   const torch::Tensor& keypoints_with_score) {
  Encoding out;
  if (UsesFoldedMaps(descriptors)) {
    out.amplitude = folded_x_proj_.Apply(x_proj_, descriptors);               // [B x C x N]
    out.phase = folded_theta_proj_.Apply(theta_proj_, keypoints_with_score);  // [B x C x N] float32
    const int64_t channels = out.amplitude.size(1);
    // [A cos(theta); A sin(theta)] straight into the merge map's dtype: no
    // float32 products, concatenation or cast in between.
    torch::Tensor wave = torch::empty({out.amplitude.size(0), 2 * channels, out.amplitude.size(2)},
                                      out.amplitude.options().dtype(ParameterType(*merge_)));  // [B x 2C x N]
    torch::Tensor cos_part = wave.narrow(1, 0, channels), sin_part = wave.narrow(1, channels, channels);
    at::mul_out(cos_part, out.amplitude, torch::cos(out.phase));
    at::mul_out(sin_part, out.amplitude, torch::sin(out.phase));
    out.encoded = descriptors + folded_merge_.Apply(merge_, wave).to(descriptors.scalar_type());
    return out;
  }
  out.amplitude = ApplySequential(x_proj_, descriptors.to(ParameterType(*x_proj_)));
  out.phase = ApplySequential(theta_proj_, keypoints_with_score.to(ParameterType(*theta_proj_)));
  const torch::Tensor wave =
      torch::cat({out.amplitude * torch::cos(out.phase), out.amplitude * torch::sin(out.phase)}, 1);  // [B x 2C x N]
  out.encoded = descriptors + ApplySequential(merge_, wave.to(ParameterType(*merge_))).to(descriptors.scalar_type());
  return out;
}

void WavePositionEncoderImpl::ToInferencePrecision(torch::ScalarType type) {
  x_proj_->to(type);
  merge_->to(type);
  theta_proj_->to(torch::kFloat32);
}

torch::Tensor NormalizeKeypoints(const torch::Tensor& keypoints, int64_t height, int64_t width) {
  const auto options = keypoints.options();
  const torch::Tensor center = torch::tensor({width / 2.0, height / 2.0}, options.dtype(torch::kFloat64)).to(options);
  const double scale = kKeypointScaleFraction * static_cast<double>(std::max(width, height));
  return (keypoints - center) / scale;
}

}  // namespace sceneglue
