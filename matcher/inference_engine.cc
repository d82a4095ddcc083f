#include "matcher/inference_engine.h"

#include "util/error.h"

namespace sceneglue {

const std::vector<std::string>& InferenceEngineNames() {
  static const std::vector<std::string> names = {"fast", "reference"};
  return names;
}

InferenceEngine ParseInferenceEngine(const std::string& name, const std::string& context) {
  if (name == "fast") return InferenceEngine::kFast;
  if (name == "reference") return InferenceEngine::kReference;
  SG_THROW(context, " must be fast or reference, got '", name, "'");
}

}  // namespace sceneglue
