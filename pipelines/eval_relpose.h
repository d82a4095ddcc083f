// `sceneglue eval relpose` and `eval relpose-pairs` as functions.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eval/relative_pose_eval.h"
#include <cstdint>

namespace sceneglue {

struct EvalRelposeOptions {
  std::string pairs, features, matches, out;
  int num_seeds = 3;
  RelativePoseEvalOptions eval;

  void Check() const;
};

struct RelposePairsOptions {
  std::string gt_model, gt_strecha, pairs, out;

  void Check() const;
};

void RunEvalRelpose(EvalRelposeOptions o);
void RunRelposePairs(const RelposePairsOptions& o);

}  // namespace sceneglue
