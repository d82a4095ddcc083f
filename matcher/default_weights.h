// Where shipped weights are looked up (torch-free).
#pragma once

#include <string>
#include <vector>

namespace sceneglue {

// The shipped SceneGlue model for SIFT features (models/): round 4 since
// 2026-12-18 (models/sceneglue_sift_round4.json; better than version 3,
// models/sceneglue_sift.safetensors, on every held-out row but homography AUC@10).
constexpr const char* kDefaultSiftWeights = "sceneglue_sift_round4.safetensors";

// Candidate paths for a shipped weights file, in look-up order:
// $SCENEGLUE_MODELS/<file>, the installed share dir, the source tree's models/.
std::vector<std::string> DefaultWeightsCandidates(const std::string& file_name);

// `explicit_path` if non-empty (it must exist), else the first existing
// candidate; "" when none exists.
std::string ResolveWeights(const std::string& explicit_path, const std::string& file_name);

}  // namespace sceneglue
