#include "matcher/precision.h"

#include "util/cpu_features.h"
#include "util/error.h"

namespace sceneglue {

Precision ParsePrecision(const std::string& text) {
  if (text == "auto") return Precision::kAuto;
  if (text == "fp32" || text == "float32") return Precision::kFloat32;
  if (text == "bf16" || text == "bfloat16") return Precision::kBFloat16;
  SG_THROW("unknown precision '", text, "' (expected auto, fp32 or bf16)");
}

std::string PrecisionName(Precision precision) {
  switch (precision) {
    case Precision::kAuto:
      return "auto";
    case Precision::kFloat32:
      return "fp32";
    case Precision::kBFloat16:
      return "bf16";
  }
  return "?";
}

Precision ResolvePrecision(Precision precision, const torch::Device& device) {
  if (precision != Precision::kAuto) return precision;
  if (device.is_cuda()) return Precision::kBFloat16;
  return CpuSupportsBf16() ? Precision::kBFloat16 : Precision::kFloat32;
}

torch::ScalarType ScalarTypeOf(Precision resolved) {
  SG_CHECK(resolved != Precision::kAuto, "ScalarTypeOf needs a resolved precision");
  return resolved == Precision::kBFloat16 ? torch::kBFloat16 : torch::kFloat32;
}

}  // namespace sceneglue
