// Which inference path the SceneGlue network runs, by name ("fast" |
// "reference") for options and flags. Torch-free.
#pragma once

#include <string>
#include <vector>

namespace sceneglue {

// kFast: fused attention, fused Sinkhorn and GEMM-form 1x1 maps where no
// gradient is needed; kReference: libtorch ops throughout (the baseline the
// fast path is tested and timed against).
enum class InferenceEngine { kFast, kReference };

// "fast" | "reference"; anything else throws naming the choices and `context`.
InferenceEngine ParseInferenceEngine(const std::string& name, const std::string& context = "engine");
const std::vector<std::string>& InferenceEngineNames();

}  // namespace sceneglue
