#include "training/parameter_average.h"

#include "util/error.h"

namespace sceneglue {

namespace {

// The averaged tensors: every parameter, then every floating-point buffer
// (BatchNorm's running statistics; its integer step count stays as it is).
std::vector<torch::Tensor> AveragedTensors(torch::nn::Module& module) {
  std::vector<torch::Tensor> out = module.parameters();
  for (const torch::Tensor& b : module.buffers()) {
    if (b.is_floating_point()) out.push_back(b);
  }
  return out;
}

}  // namespace

ParameterAverage::ParameterAverage(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& p : AveragedTensors(module)) shadow_.push_back(p.detach().to(torch::kFloat32).clone());
}

void ParameterAverage::Update(torch::nn::Module& module, double decay) {
  SG_CHECK(decay >= 0 && decay < 1, "parameter average: decay must lie in [0, 1), got ", decay);
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> params = AveragedTensors(module);
  SG_CHECK(params.size() == shadow_.size(), "parameter average: ", params.size(), " parameters, the average has ",
           shadow_.size());
  for (size_t i = 0; i < params.size(); ++i) shadow_[i].mul_(decay).add_(params[i].detach(), 1.0 - decay);
}

void ParameterAverage::Swap(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> params = AveragedTensors(module);
  SG_CHECK(params.size() == shadow_.size(), "parameter average: ", params.size(), " parameters, the average has ",
           shadow_.size());
  for (size_t i = 0; i < params.size(); ++i) {
    torch::Tensor p = params[i].detach();
    SG_CHECK(p.sizes() == shadow_[i].sizes(), "parameter average: parameter ", i, " is ", p.sizes(), ", its average ",
             shadow_[i].sizes());
    const torch::Tensor current = p.to(torch::kFloat32).clone();
    p.copy_(shadow_[i]);
    shadow_[i] = current;
  }
}

}  // namespace sceneglue
