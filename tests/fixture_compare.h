// Comparison of recorded intermediates against reference fixture tensors.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "matcher/safetensors.h"

namespace sceneglue::testing {

struct TensorComparison {
  std::string name;
  double max_abs_diff = 0.0;
  double max_abs_reference = 0.0;
  double tolerance = 0.0;
  bool shape_ok = true;
  bool passed = true;
};

// Float tensors pass when max|got - ref| <= abs_tol + rel_tol * max|ref|;
// integer tensors must be identical.
inline TensorComparison CompareTensor(const std::string& name, const torch::Tensor& got,
                                      const torch::Tensor& reference, double rel_tol,
                                      double abs_tol) {
  TensorComparison c;
  c.name = name;
  if (got.sizes() != reference.sizes()) {
    c.shape_ok = c.passed = false;
    return c;
  }
  if (!reference.is_floating_point()) {
    c.passed = torch::equal(got.to(torch::kInt64), reference.to(torch::kInt64));
    c.max_abs_diff = c.passed ? 0.0 : 1.0;
    return c;
  }
  const torch::Tensor g = got.to(torch::kFloat64), r = reference.to(torch::kFloat64);
  c.max_abs_diff = r.numel() ? (g - r).abs().max().item<double>() : 0.0;
  c.max_abs_reference = r.numel() ? r.abs().max().item<double>() : 0.0;
  c.tolerance = abs_tol + rel_tol * c.max_abs_reference;
  c.passed = c.max_abs_diff <= c.tolerance;
  return c;
}

}  // namespace sceneglue::testing
