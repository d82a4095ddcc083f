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
  return ln_->forward(x.transpose(1, 2)).transpose(1, 2);
}

torch::nn::Conv1d PointwiseConv(int64_t in_channels, int64_t out_channels) {
  return torch::nn::Conv1d(torch::nn::Conv1dOptions(in_channels, out_channels, 1));
}

torch::Tensor SplitHeads(const torch::Tensor& x, int64_t num_heads) {
  // [B x C x N] -> [B x C/h x h x N]
  return x.reshape({x.size(0), x.size(1) / num_heads, num_heads, x.size(2)});
}

}  // namespace sceneglue
