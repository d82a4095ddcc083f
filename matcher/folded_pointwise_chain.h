// A chain of 1x1 maps (Conv1d, eval-mode BatchNormLayer, ReLU) as GEMMs at
// inference: each BatchNorm folded into the map before it, each ReLU applied
// in place on that map's output.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <mutex>
#include <vector>

namespace sceneglue {

class FoldedPointwiseChain {
 public:
  // True when `layers` is a chain this class can fold: Conv1d (kernel 1),
  // each optionally followed by one BatchNormLayer and then one ReLU.
  static bool CanFold(const torch::nn::Sequential& layers);

  // x [B x Cin x N] -> what layers->forward(x) gives in eval mode, in the
  // maps' dtype. Inference only (no autograd, the BatchNorms in eval mode);
  // the folded maps are computed in float32 on first use and again whenever
  // a parameter or buffer of `layers` changes (storage, version or type).
  // Thread-safe: pairs matched in parallel share the model.
  torch::Tensor Apply(const torch::nn::Sequential& layers, const torch::Tensor& x);

 private:
  struct Map {
    torch::Tensor weight;  // [Cout x Cin], the conv's dtype
    torch::Tensor bias;    // [Cout x 1], the conv's dtype
    bool relu = false;
  };
  // The maps of `layers` now (a copy: the tensors are shared).
  std::vector<Map> Maps(const torch::nn::Sequential& layers);

  std::vector<Map> maps_;
  std::vector<int64_t> version_;
  std::shared_ptr<std::mutex> mutex_ = std::make_shared<std::mutex>();  // a pointer: the owner stays copyable
};

}  // namespace sceneglue
