// Conversions between safetensors records and torch tensors, and the
// recorder that captures named intermediates for parity tests.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "storage/safetensors.h"

namespace sceneglue {

// Copies a safetensors record into a new CPU tensor of the same dtype.
torch::Tensor ToTorch(const SafeTensor& tensor);
// Copies a tensor (any device, contiguous or not) into a safetensors record,
// converting to `dtype`.
SafeTensor FromTorch(const torch::Tensor& tensor, DType dtype);
DType DTypeOf(const torch::Tensor& tensor);

// Collects named intermediate tensors when enabled; a disabled recorder costs
// one branch per call. Keys follow the fixture names (`wave_theta0`, ...).
class Recorder {
 public:
  Recorder() = default;
  explicit Recorder(std::map<std::string, torch::Tensor>* sink) : sink_(sink) {}
  bool Enabled() const { return sink_ != nullptr; }
  void Record(const std::string& key, const torch::Tensor& value) const {
    if (sink_ != nullptr) (*sink_)[key] = value.detach().to(torch::kFloat32).clone();
  }

 private:
  std::map<std::string, torch::Tensor>* sink_ = nullptr;
};

// LayerNorm over the channel dimension of each token of a [B x C x N] tensor
// (the official `TransLN`): the affine parameters live in the child `ln`.
class TransLNImpl : public torch::nn::Module {
 public:
  explicit TransLNImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& x);  // [B x C x N] -> [B x C x N]
  // Inference on the CPU (float32 / bfloat16 x, no autograd): GELU(LN(x + b))
  // with the preceding map's bias b [C] (undefined: none) and the GELU
  // (gelu = false: none) folded into the normalisation's passes.
  torch::Tensor ForwardFused(const torch::Tensor& x, const torch::Tensor& input_bias, bool gelu);

 private:
  torch::nn::LayerNorm ln_{nullptr};
};
TORCH_MODULE(TransLN);

// BatchNorm1d over channels with the official parameter / buffer names
// (weight, bias, running_mean, running_var, num_batches_tracked), eps 1e-5,
// momentum 0.1. It casts its input to the parameters' dtype: under bf16
// autocast (float32 master weights) the preceding conv emits bf16 and the CPU
// kernel needs matching dtypes, so normalisation runs in float32.
class BatchNormLayerImpl : public torch::nn::Module {
 public:
  explicit BatchNormLayerImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& x);  // [B x C x N]

 private:
  torch::Tensor weight_, bias_, running_mean_, running_var_, num_batches_tracked_;
};
TORCH_MODULE(BatchNormLayer);

// A per-token linear map stored as the official Conv1d with kernel size 1
// (weight [out x in x 1], bias [out]).
torch::nn::Conv1d PointwiseConv(int64_t in_channels, int64_t out_channels);

// x [B x Cin x N] -> [B x Cout x N] through a pointwise map (weight
// [Cout x Cin x 1], bias [Cout]): one GEMM (addmm) per batch item when no
// gradient is recorded (oneDNN's convolution cost ~25% more at these shapes),
// else the convolution, whose graph training needs.
torch::Tensor ApplyPointwise(const torch::Tensor& weight, const torch::Tensor& bias, const torch::Tensor& x);
torch::Tensor ApplyPointwise(const torch::nn::Conv1d& conv, const torch::Tensor& x);

// The dtype of a module's (first) parameter: what its maps compute in.
torch::ScalarType ParameterType(const torch::nn::Module& module);

// A Sequential's forward with its Conv1d layers run by ApplyPointwise.
torch::Tensor ApplySequential(const torch::nn::Sequential& layers, const torch::Tensor& x);

// What a set of tensors is now, to key what is computed from them: a change of
// storage (loading, a cast) or an in-place update (an optimiser step) changes
// one of its entries.
std::vector<int64_t> ParameterVersion(const std::vector<torch::Tensor>& parameters);

// Splits [B x C x N] into heads as the official code does, `view(B, C/h, h, N)`:
// channel c = d*h + head, the head index varying fastest.
torch::Tensor SplitHeads(const torch::Tensor& x, int64_t num_heads);

}  // namespace sceneglue
