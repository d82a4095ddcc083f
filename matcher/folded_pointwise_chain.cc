#include "matcher/folded_pointwise_chain.h"

#include "matcher/torch_utils.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// BatchNormLayer's eps (torch_utils.cc): the folded scale is gamma / sqrt(var + eps).
constexpr double kBatchNormEps = 1e-5;

enum class LayerKind { kConv, kBatchNorm, kRelu, kOther };

LayerKind KindOf(const std::shared_ptr<torch::nn::Module>& layer) {
  if (const auto conv = std::dynamic_pointer_cast<torch::nn::Conv1dImpl>(layer)) {
    const auto& options = conv->options;
    const bool pointwise = options.kernel_size()->at(0) == 1 && options.stride()->at(0) == 1 && options.groups() == 1 &&
                           options.dilation()->at(0) == 1;
    return pointwise ? LayerKind::kConv : LayerKind::kOther;
  }
  if (std::dynamic_pointer_cast<BatchNormLayerImpl>(layer)) return LayerKind::kBatchNorm;
  if (std::dynamic_pointer_cast<torch::nn::ReLUImpl>(layer)) return LayerKind::kRelu;
  return LayerKind::kOther;
}

// Everything the folded maps are computed from: a change of any makes them stale.
std::vector<torch::Tensor> SourceTensors(const torch::nn::Sequential& layers) {
  std::vector<torch::Tensor> tensors = layers->parameters();
  for (const torch::Tensor& buffer : layers->buffers()) {
    if (buffer.is_floating_point()) tensors.push_back(buffer);  // not num_batches_tracked
  }
  return tensors;
}

}  // namespace

bool FoldedPointwiseChain::CanFold(const torch::nn::Sequential& layers) {
  LayerKind previous = LayerKind::kOther;
  bool any_conv = false;
  for (const auto& layer : *layers.ptr()) {
    const LayerKind kind = KindOf(layer.ptr());
    const bool follows_map = previous == LayerKind::kConv || previous == LayerKind::kBatchNorm;
    if (kind == LayerKind::kOther || (kind == LayerKind::kBatchNorm && previous != LayerKind::kConv) ||
        (kind == LayerKind::kRelu && !follows_map)) {
      return false;
    }
    any_conv = any_conv || kind == LayerKind::kConv;
    previous = kind;
  }
  return any_conv;
}

std::vector<FoldedPointwiseChain::Map> FoldedPointwiseChain::Maps(const torch::nn::Sequential& layers) {
  std::lock_guard<std::mutex> lock(*mutex_);
  const std::vector<int64_t> version = ParameterVersion(SourceTensors(layers));
  if (version == version_) return maps_;
  torch::NoGradGuard no_grad;
  std::vector<Map> maps;
  // Float32 copies of the map being built, rounded to its dtype when complete.
  torch::Tensor weight, bias;
  torch::ScalarType type = torch::kFloat32;
  auto finish = [&](bool relu) {
    maps.push_back(Map{weight.to(type).contiguous(), bias.to(type).unsqueeze(1).contiguous(), relu});
    weight = bias = torch::Tensor();
  };
  for (const auto& layer : *layers.ptr()) {
    switch (KindOf(layer.ptr())) {
      case LayerKind::kConv: {
        if (weight.defined()) finish(false);
        const auto conv = std::dynamic_pointer_cast<torch::nn::Conv1dImpl>(layer.ptr());
        type = conv->weight.scalar_type();
        weight = conv->weight.squeeze(2).to(torch::kFloat32);  // [Cout x Cin]
        bias = conv->bias.defined() ? conv->bias.to(torch::kFloat32) : torch::zeros({weight.size(0)});
        break;
      }
      case LayerKind::kBatchNorm: {
        // gamma (W x + b - mean) / sqrt(var + eps) + beta = (s W) x + s (b - mean) + beta.
        const auto parameters = layer.ptr()->named_parameters(/*recurse=*/false);
        const auto buffers = layer.ptr()->named_buffers(/*recurse=*/false);
        const torch::Tensor scale = parameters["weight"].to(torch::kFloat32) /
                                    torch::sqrt(buffers["running_var"].to(torch::kFloat32) + kBatchNormEps);
        weight = weight * scale.unsqueeze(1);
        bias = (bias - buffers["running_mean"].to(torch::kFloat32)) * scale + parameters["bias"].to(torch::kFloat32);
        break;
      }
      case LayerKind::kRelu:
        finish(true);
        break;
      case LayerKind::kOther:
        SG_THROW("folded pointwise chain: layer ", layer.ptr()->name(), " cannot be folded");
    }
  }
  if (weight.defined()) finish(false);
  maps_ = maps;
  version_ = version;
  return maps;
}

torch::Tensor FoldedPointwiseChain::Apply(const torch::nn::Sequential& layers, const torch::Tensor& x) {
  SG_CHECK(!torch::GradMode::is_enabled() && !layers->is_training(),
           "folded pointwise chain: inference only (no autograd, eval mode)");
  SG_CHECK(CanFold(layers), "folded pointwise chain: the layers are not Conv1d [BatchNorm] [ReLU] ...");
  SG_CHECK(x.dim() == 3, "folded pointwise chain: expected [B x C x N], got ", x.sizes());
  const std::vector<Map> maps = Maps(layers);
  std::vector<torch::Tensor> outputs;
  for (int64_t b = 0; b < x.size(0); ++b) {
    torch::Tensor y = x[b].to(maps.front().weight.scalar_type());  // [Cin x N]
    for (const Map& map : maps) {
      SG_CHECK(y.size(0) == map.weight.size(1), "folded pointwise chain: a map of ", map.weight.sizes(),
               " does not apply to ", y.sizes());
      y = torch::addmm(map.bias, map.weight, y.to(map.weight.scalar_type()));
      if (map.relu) y.relu_();
    }
    outputs.push_back(y);
  }
  return x.size(0) == 1 ? outputs[0].unsqueeze(0) : torch::stack(outputs);
}

}  // namespace sceneglue
