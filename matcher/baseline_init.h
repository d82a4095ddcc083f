// Initialisation that makes an untrained SceneGlue network equal optimal
// transport on descriptor similarities, so that training starts from the
// descriptor baseline instead of from noise:
//  - every residual branch (position-encoder merge, attention-block MLPs,
//    keypoint MLP) ends in a zero layer, so each block is the identity;
//  - the input projection (when present) copies the first descriptor block;
//  - final_proj = a * I with a^2 / sqrt(C) = 1 / temperature, so the score
//    matrix is S / temperature for the descriptor similarities S;
//  - bin_score = dustbin_similarity / temperature.
// Keys and shapes are the official ones; nothing is added to the model.
#pragma once

#include "matcher/sceneglue_model.h"

namespace sceneglue {

struct BaselineInitOptions {
  double temperature = 0.02;         // scores = similarity / temperature
  double dustbin_similarity = 0.85;  // a keypoint prefers the dustbin below this similarity
  void Check() const;
};

// Returns the number of parameters it set (the zeroed branches, projections
// and bin_score). Throws Error when a module the baseline needs is missing.
int InitializeAsDescriptorBaseline(SceneGlueModelImpl& model, const BaselineInitOptions& options);

}  // namespace sceneglue
