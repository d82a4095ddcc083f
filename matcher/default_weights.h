// Where shipped weights are looked up (torch-free).
#pragma once

#include <string>
#include <vector>

namespace sceneglue {

// The shipped SceneGlue model for SIFT features (models/): round 15 since
// 2026-12-22 (models/sceneglue_sift_round15.json: round 11 trained on with a
// moving average of its weights), chosen by issue #26's rule (mean and worst
// pose AUC@10 - nn over the real validation scenes: +2.23 / -0.05 against
// round 11's +0.55 / -1.74 and round 4's -0.42 / -5.73).
constexpr const char* kDefaultSiftWeights = "sceneglue_sift_round15.safetensors";

// Candidate paths for a shipped weights file, in look-up order:
// $SCENEGLUE_MODELS/<file>, the installed share dir, the source tree's models/.
std::vector<std::string> DefaultWeightsCandidates(const std::string& file_name);

// `explicit_path` if non-empty (it must exist), else the first existing
// candidate; "" when none exists.
std::string ResolveWeights(const std::string& explicit_path, const std::string& file_name);

}  // namespace sceneglue
