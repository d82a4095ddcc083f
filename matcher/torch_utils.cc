#include "matcher/torch_utils.h"

#include <cstring>

#include "util/error.h"

namespace sceneglue {
namespace {

torch::ScalarType ScalarTypeOf(DType dtype) {
  switch (dtype) {
    case DType::kF32: return torch::kFloat32;
    case DType::kF16: return torch::kFloat16;
    case DType::kBF16: return torch::kBFloat16;
    case DType::kI64: return torch::kInt64;
  }
  SG_THROW("unknown DType value ", static_cast<int>(dtype));
}

}  // namespace

DType DTypeOf(const torch::Tensor& tensor) {
  switch (tensor.scalar_type()) {
    case torch::kFloat32: return DType::kF32;
    case torch::kFloat16: return DType::kF16;
    case torch::kBFloat16: return DType::kBF16;
    case torch::kInt64: return DType::kI64;
    default: SG_THROW("tensor dtype ", tensor.scalar_type(), " has no safetensors equivalent here");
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
  // Cast to the parameters' dtype: float32 under bf16 autocast (LayerNorm in
  // float32), a no-op when the whole model runs in one dtype.
  return ln_->forward(x.transpose(1, 2).to(ln_->weight.scalar_type())).transpose(1, 2);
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

torch::Tensor SplitHeads(const torch::Tensor& x, int64_t num_heads) {
  // [B x C x N] -> [B x C/h x h x N]
  return x.reshape({x.size(0), x.size(1) / num_heads, num_heads, x.size(2)});
}

}  // namespace sceneglue
