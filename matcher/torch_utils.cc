#include "matcher/torch_utils.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "matcher/channel_layer_norm.h"
#include "util/error.h"

namespace sceneglue {
namespace {

torch::ScalarType ScalarTypeOf(DType dtype) {
  switch (dtype) {
    case DType::kF32:
      return torch::kFloat32;
    case DType::kF16:
      return torch::kFloat16;
    case DType::kBF16:
      return torch::kBFloat16;
    case DType::kI64:
      return torch::kInt64;
  }
  SG_THROW("unknown DType value ", static_cast<int>(dtype));
}

}  // namespace

DType DTypeOf(const torch::Tensor& tensor) {
  switch (tensor.scalar_type()) {
    case torch::kFloat32:
      return DType::kF32;
    case torch::kFloat16:
      return DType::kF16;
    case torch::kBFloat16:
      return DType::kBF16;
    case torch::kInt64:
      return DType::kI64;
    default:
      SG_THROW("tensor dtype ", tensor.scalar_type(), " has no safetensors equivalent here");
  }
}

torch::Tensor ToTorch(const SafeTensor& tensor) {
  torch::Tensor out = torch::empty(tensor.shape, torch::TensorOptions().dtype(ScalarTypeOf(tensor.dtype)));
  if (!tensor.data.empty()) std::memcpy(out.data_ptr(), tensor.data.data(), tensor.data.size());
  return out;
}

SafeTensor FromTorch(const torch::Tensor& tensor, DType dtype) {
  const torch::Tensor cpu = tensor.detach().to(torch::kCPU, ScalarTypeOf(dtype)).contiguous();
  SafeTensor out;
  out.dtype = dtype;
  out.shape.assign(cpu.sizes().begin(), cpu.sizes().end());
  out.data.resize(cpu.numel() * DTypeSize(dtype));
  if (!out.data.empty()) std::memcpy(out.data.data(), cpu.data_ptr(), out.data.size());
  return out;
}

TransLNImpl::TransLNImpl(int64_t channels) {
  ln_ = register_module("ln", torch::nn::LayerNorm(torch::nn::LayerNormOptions({channels}).eps(1e-5)));
}

torch::Tensor TransLNImpl::forward(const torch::Tensor& x) {
  if (!torch::GradMode::is_enabled()) {
    // Inference: LayerNorm in float32 whatever the model's dtype (as autocast
    // does; a bf16 LayerNorm was 2.4x slower and is less exact), and the result
    // back in x's dtype and [B x C x N] memory order, so that the GELU and the
    // 1x1 map after it read contiguous data. On the CPU by the channel kernel
    // (no transposes); elsewhere by two transposing copies around layer_norm.
    const int64_t channels = x.size(1);
    const auto type = x.scalar_type();
    if (x.device().is_cpu() && x.dim() == 3 && (type == torch::kFloat32 || type == torch::kBFloat16)) {
      return ForwardFused(x, torch::Tensor(), false);
    }
    torch::Tensor tokens = torch::empty({x.size(0), x.size(2), channels}, x.options().dtype(torch::kFloat32));
    tokens.copy_(x.transpose(1, 2));  // [B x N x C] float32
    const torch::Tensor normalized = torch::layer_norm(tokens, {channels}, ln_->weight.to(torch::kFloat32),
                                                       ln_->bias.to(torch::kFloat32), ln_->options.eps());
    torch::Tensor out = torch::empty(x.sizes(), x.options());
    out.copy_(normalized.transpose(1, 2));  // [B x C x N] in x's dtype
    return out;
  }
  // Training: cast to the parameters' dtype (float32 under bf16 autocast:
  // LayerNorm in float32), a no-op when the whole model runs in one dtype.
  return ln_->forward(x.transpose(1, 2).to(ln_->weight.scalar_type())).transpose(1, 2);
}

torch::Tensor TransLNImpl::ForwardFused(const torch::Tensor& x, const torch::Tensor& input_bias, bool gelu) {
  const auto type = x.scalar_type();
  SG_CHECK(!torch::GradMode::is_enabled() && x.device().is_cpu() && x.dim() == 3 &&
               (type == torch::kFloat32 || type == torch::kBFloat16),
           "fused layer norm: CPU float32/bfloat16 [B x C x N] inference only, got ", x.sizes(), " ", type);
  const int64_t channels = x.size(1);
  SG_CHECK(!input_bias.defined() || input_bias.numel() == channels, "fused layer norm: input bias of ",
           input_bias.numel(), " for ", channels, " channels");
  const torch::Tensor input = x.contiguous();
  torch::Tensor out = torch::empty_like(input);
  const torch::Tensor gamma = ln_->weight.to(torch::kFloat32).contiguous();
  const torch::Tensor beta = ln_->bias.to(torch::kFloat32).contiguous();
  const torch::Tensor bias = input_bias.defined() ? input_bias.to(torch::kFloat32).contiguous() : input_bias;
  const ChannelLayerNormFusion fusion{bias.defined() ? bias.data_ptr<float>() : nullptr, gelu};
  const int threads = std::max(1, at::get_num_threads());
  const float eps = static_cast<float>(ln_->options.eps());
  const int64_t tokens = input.size(2), stride = channels * tokens;
  for (int64_t b = 0; b < input.size(0); ++b) {
    if (type == torch::kBFloat16) {
      const auto* in = reinterpret_cast<const uint16_t*>(input.data_ptr<at::BFloat16>()) + b * stride;
      auto* o = reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>()) + b * stride;
      ChannelLayerNorm(in, o, channels, tokens, gamma.data_ptr<float>(), beta.data_ptr<float>(), eps, threads, fusion);
    } else {
      ChannelLayerNorm(input.data_ptr<float>() + b * stride, out.data_ptr<float>() + b * stride, channels, tokens,
                       gamma.data_ptr<float>(), beta.data_ptr<float>(), eps, threads, fusion);
    }
  }
  return out;
}

namespace {
constexpr double kBatchNormEps = 1e-5;
constexpr double kBatchNormMomentum = 0.1;
}  // namespace

BatchNormLayerImpl::BatchNormLayerImpl(int64_t channels) {
  weight_ = register_parameter("weight", torch::ones({channels}));
  bias_ = register_parameter("bias", torch::zeros({channels}));
  running_mean_ = register_buffer("running_mean", torch::zeros({channels}));
  running_var_ = register_buffer("running_var", torch::ones({channels}));
  num_batches_tracked_ = register_buffer("num_batches_tracked", torch::zeros({}, torch::kInt64));
}

torch::Tensor BatchNormLayerImpl::forward(const torch::Tensor& x) {
  if (is_training()) {
    torch::NoGradGuard no_grad;
    num_batches_tracked_ += 1;
  }
  return torch::batch_norm(x.to(weight_.scalar_type()), weight_, bias_, running_mean_, running_var_, is_training(),
                           kBatchNormMomentum, kBatchNormEps, /*cudnn_enabled=*/false);
}

torch::nn::Conv1d PointwiseConv(int64_t in_channels, int64_t out_channels) {
  return torch::nn::Conv1d(torch::nn::Conv1dOptions(in_channels, out_channels, 1));
}

torch::Tensor ApplyPointwise(const torch::Tensor& weight, const torch::Tensor& bias, const torch::Tensor& x) {
  SG_CHECK(weight.dim() == 3 && weight.size(2) == 1 && x.dim() == 3 && x.size(1) == weight.size(1),
           "pointwise map: weight ", weight.sizes(), " does not apply to input ", x.sizes());
  if (torch::GradMode::is_enabled()) return torch::conv1d(x, weight, bias);
  const torch::Tensor matrix = weight.squeeze(2);  // [Cout x Cin]
  const torch::Tensor column_bias = bias.defined() ? bias.unsqueeze(1) : torch::zeros({1, 1}, x.options());
  std::vector<torch::Tensor> outputs;
  for (int64_t b = 0; b < x.size(0); ++b) outputs.push_back(torch::addmm(column_bias, matrix, x[b]));
  return x.size(0) == 1 ? outputs[0].unsqueeze(0) : torch::stack(outputs);
}

torch::Tensor ApplyPointwise(const torch::nn::Conv1d& conv, const torch::Tensor& x) {
  return ApplyPointwise(conv->weight, conv->bias, x);
}

torch::ScalarType ParameterType(const torch::nn::Module& module) {
  const std::vector<torch::Tensor> parameters = module.parameters();
  SG_CHECK(!parameters.empty(), "module ", module.name(), " has no parameters");
  return parameters.front().scalar_type();
}

torch::Tensor ApplySequential(const torch::nn::Sequential& layers, const torch::Tensor& x) {
  torch::Tensor y = x;
  for (auto& layer : *layers.ptr()) {
    if (const auto conv = std::dynamic_pointer_cast<torch::nn::Conv1dImpl>(layer.ptr())) {
      y = ApplyPointwise(conv->weight, conv->bias, y);
    } else {
      y = layer.forward<torch::Tensor>(y);
    }
  }
  return y;
}

std::vector<int64_t> ParameterVersion(const std::vector<torch::Tensor>& parameters) {
  std::vector<int64_t> version;
  for (const torch::Tensor& p : parameters) {
    version.push_back(reinterpret_cast<int64_t>(p.data_ptr()));
    version.push_back(static_cast<int64_t>(p._version()));
    version.push_back(static_cast<int64_t>(p.scalar_type()));
  }
  return version;
}

torch::Tensor SplitHeads(const torch::Tensor& x, int64_t num_heads) {
  // [B x C x N] -> [B x C/h x h x N]
  return x.reshape({x.size(0), x.size(1) / num_heads, num_heads, x.size(2)});
}

}  // namespace sceneglue
