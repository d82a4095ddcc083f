// An exponential moving average of a module's parameters (Polyak averaging):
// after each optimiser step shadow <- decay * shadow + (1 - decay) * p. The
// averaged weights are what validation, --keep-best and the final model see
// when a run asks for it (--ema-decay): a run passes through good states it
// does not keep (docs/TRAINING.md, rounds 9-13); the average smooths over the
// last ~1 / (1 - decay) steps instead of taking one step's weights.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace sceneglue {

class ParameterAverage {
 public:
  // Starts the average at the module's current parameters.
  explicit ParameterAverage(torch::nn::Module& module);

  // shadow <- decay * shadow + (1 - decay) * p for every parameter and float
  // buffer (BatchNorm statistics); decay in [0, 1).
  void Update(torch::nn::Module& module, double decay);

  // Exchanges the module's parameters with the average, in place: call it
  // again to undo. The module must be the one the average was made from.
  void Swap(torch::nn::Module& module);

 private:
  std::vector<torch::Tensor> shadow_;  // float32 copies, in parameters() order
};

// Swaps in the average for one scope (validation, saving) and back at its end.
class SwappedParameters {
 public:
  SwappedParameters(ParameterAverage* average, torch::nn::Module& module) : average_(average), module_(module) {
    if (average_ != nullptr) average_->Swap(module_);
  }
  ~SwappedParameters() {
    if (average_ != nullptr) average_->Swap(module_);
  }
  SwappedParameters(const SwappedParameters&) = delete;
  SwappedParameters& operator=(const SwappedParameters&) = delete;

 private:
  ParameterAverage* average_;
  torch::nn::Module& module_;
};

}  // namespace sceneglue
