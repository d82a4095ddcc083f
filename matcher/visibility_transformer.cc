#include "matcher/visibility_transformer.h"

#include <cmath>

#include "matcher/parallel_attention_block.h"

namespace sceneglue {
namespace {

// The classification head's widths are fixed in the official code for any C.
constexpr int64_t kHeadWidths[] = {64, 16, 4};
constexpr int64_t kNumClasses = 2;
constexpr int64_t kChannelMixRatio = 4;

}  // namespace

PointwiseMlpImpl::PointwiseMlpImpl(int64_t in_channels, int64_t hidden_channels, int64_t out_channels) {
  fc1_ = register_module("fc1", PointwiseConv(in_channels, hidden_channels));
  fc2_ = register_module("fc2", PointwiseConv(hidden_channels, out_channels));
}

torch::Tensor PointwiseMlpImpl::forward(const torch::Tensor& x) {
  return ApplyPointwise(fc2_, torch::gelu(ApplyPointwise(fc1_, x)));
}

VisibilityTransformerImpl::VisibilityTransformerImpl(int64_t channels, int64_t num_heads, int64_t num_tokens)
    : num_heads_(num_heads), scale_(1.0 / std::sqrt(static_cast<double>(channels / num_heads))) {
  const int64_t c = channels;
  merge_ = register_module("merge", PointwiseConv(c, c));
  proj_ = register_module("proj", torch::nn::ModuleList(PointwiseConv(c, c), PointwiseConv(c, c), PointwiseConv(c, c)));
  mlp_ = register_module(
      "mlp", torch::nn::Sequential(PointwiseConv(2 * c, 2 * c), torch::nn::GELU(), PointwiseConv(2 * c, c)));
  norm0_ = register_module("norm0", TransLN(c));
  norm1_ = register_module("norm1", TransLN(c));
  grouping_ = register_module(
      "grouping",
      torch::nn::Sequential(PointwiseConv(c, kHeadWidths[0]), TransLN(kHeadWidths[0]), torch::nn::GELU(),
                            PointwiseConv(kHeadWidths[0], kHeadWidths[1]), TransLN(kHeadWidths[1]), torch::nn::GELU(),
                            PointwiseConv(kHeadWidths[1], kHeadWidths[2]), TransLN(kHeadWidths[2]), torch::nn::GELU(),
                            PointwiseConv(kHeadWidths[2], kNumClasses)));
  mlp_s_ = register_module("mlp_s", PointwiseMlp(num_tokens, c / 2, num_tokens));
  mlp_c_ = register_module("mlp_c", PointwiseMlp(c, kChannelMixRatio * c, c));
}

torch::Tensor VisibilityTransformerImpl::forward(const torch::Tensor& scene_tokens_in,
                                                 const torch::Tensor& descriptors_in, const Recorder& recorder,
                                                 const std::string& suffix) {
  // Inputs from a float32 residual stream (ResidualStreamType) run in the weights' type.
  const torch::ScalarType compute = merge_->weight.scalar_type();
  const torch::Tensor scene_tokens = scene_tokens_in.to(compute), descriptors = descriptors_in.to(compute);
  const int64_t batch = descriptors.size(0);
  const int64_t channels = descriptors.size(1);
  const int64_t n = descriptors.size(2);

  // Token mixing over [B x T x C], then channel mixing over [B x C x T].
  torch::Tensor tokens = scene_tokens + mlp_s_->forward(scene_tokens.transpose(1, 2)).transpose(1, 2);
  tokens = tokens + mlp_c_->forward(tokens);
  recorder.Record("decoder_group_token_mixed" + suffix, tokens);

  // Keypoints query the scene tokens.
  // 1x1 maps through ApplyPointwise: one GEMM each at inference.
  auto projection = [&](size_t i) { return torch::nn::Conv1d(proj_->ptr<torch::nn::Conv1dImpl>(i)); };
  const torch::Tensor query = SplitHeads(ApplyPointwise(projection(0), descriptors), num_heads_);
  const torch::Tensor key = SplitHeads(ApplyPointwise(projection(1), tokens), num_heads_);
  const torch::Tensor value = SplitHeads(ApplyPointwise(projection(2), tokens), num_heads_);
  const torch::Tensor message = ApplyPointwise(
      merge_, MultiHeadAttention(query, key, value, scale_, torch::GradMode::is_enabled() ? 0 : attention_tile_rows_)
                  .reshape({batch, channels, n}));
  recorder.Record("decoder_attn_msg" + suffix, message);

  const torch::Tensor decoded =
      descriptors + norm1_->forward(ApplySequential(mlp_, torch::cat({descriptors, norm0_->forward(message)}, 1)));
  recorder.Record("decoder_x_decode" + suffix, decoded);

  const torch::Tensor classes = torch::softmax(ApplySequential(grouping_, decoded), 1);  // [B x 2 x N]
  recorder.Record("decoder_softmax" + suffix, classes);
  torch::Tensor visibility = classes.select(1, 0);  // [B x N]
  recorder.Record("visibility" + suffix, visibility);
  return visibility;
}

}  // namespace sceneglue
