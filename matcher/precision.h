// Inference precision: float32, or bfloat16 compute with float32 where the
// numerics need it (keypoint normalisation, scores, Sinkhorn, outputs).
#pragma once

#include <torch/torch.h>

#include <string>

namespace sceneglue {

enum class Precision { kAuto, kFloat32, kBFloat16 };

// "auto" | "fp32" | "bf16"; throws Error naming the value otherwise.
Precision ParsePrecision(const std::string& text);
std::string PrecisionName(Precision precision);

// kAuto becomes kBFloat16 where the CPU has native bf16 (AMX / AVX512-BF16)
// or the module lives on CUDA, and kFloat32 elsewhere.
Precision ResolvePrecision(Precision precision, const torch::Device& device = torch::kCPU);

torch::ScalarType ScalarTypeOf(Precision resolved);

}  // namespace sceneglue
