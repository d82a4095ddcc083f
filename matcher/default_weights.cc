#include "matcher/default_weights.h"

#include <cstdlib>
#include <filesystem>

#include "util/error.h"

namespace sceneglue {

std::vector<std::string> DefaultWeightsCandidates(const std::string& file_name) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("SCENEGLUE_MODELS")) candidates.push_back(std::string(env) + "/" + file_name);
  candidates.push_back(std::string(SCENEGLUE_INSTALL_MODELS_DIR) + "/" + file_name);
  candidates.push_back(std::string(SCENEGLUE_SOURCE_MODELS_DIR) + "/" + file_name);
  return candidates;
}

std::string ResolveWeights(const std::string& explicit_path, const std::string& file_name) {
  if (!explicit_path.empty()) {
    SG_CHECK(std::filesystem::exists(explicit_path), explicit_path, ": weights file not found");
    return explicit_path;
  }
  for (const std::string& candidate : DefaultWeightsCandidates(file_name)) {
    if (std::filesystem::exists(candidate)) return candidate;
  }
  return "";
}

}  // namespace sceneglue
