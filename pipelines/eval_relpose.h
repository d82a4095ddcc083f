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
  // Instead of `matches`: a COLMAP database whose two-view geometries'
  // inlier matches are evaluated (what the mapper gets after verification;
  // `features` must then hold the database's keypoints, e.g. sfm's
  // features_refined.h5 after `--refine`). A pair without a geometry has no matches.
  std::string database;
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
