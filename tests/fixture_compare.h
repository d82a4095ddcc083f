// Fixture helpers: the stored network inputs, and the comparison of recorded
// intermediates against the reference tensors.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "matcher/sceneglue_model.h"
#include "matcher/torch_utils.h"
#include "storage/safetensors.h"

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
inline TensorComparison CompareTensor(const std::string& name, const torch::Tensor& got, const torch::Tensor& reference,
                                      double rel_tol, double abs_tol) {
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

// The network inputs stored in a matcher fixture's io file.
inline MatchInput InputFromFixture(const SafetensorsFile& io) {
  MatchInput input;
  input.keypoints0 = ToTorch(io.Get("keypoints0"));
  input.keypoints1 = ToTorch(io.Get("keypoints1"));
  input.scores0 = ToTorch(io.Get("scores0"));
  input.scores1 = ToTorch(io.Get("scores1"));
  input.descriptors0 = ToTorch(io.Get("descriptors0"));
  input.descriptors1 = ToTorch(io.Get("descriptors1"));
  const torch::Tensor hw0 = ToTorch(io.Get("image0_hw")), hw1 = ToTorch(io.Get("image1_hw"));
  input.height0 = hw0[0].item<int64_t>();
  input.width0 = hw0[1].item<int64_t>();
  input.height1 = hw1[0].item<int64_t>();
  input.width1 = hw1[1].item<int64_t>();
  return input;
}

}  // namespace sceneglue::testing
