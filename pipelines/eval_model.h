// `sceneglue eval model` as a function.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sceneglue {

struct EvalModelOptions {
  std::string model, gt_model, gt_strecha;

  void Check() const;
};

void RunEvalModel(const EvalModelOptions& o);

}  // namespace sceneglue
