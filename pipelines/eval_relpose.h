// `sceneglue eval relpose` and `eval relpose-pairs` as functions.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <cstdint>
#include "eval/relative_pose_eval.h"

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
  // Difficulty strata: quantile strata of the GT relative rotation (3:
  // terciles; 0: none) and, given a model with 3D points of the pairs'
  // images (`overlap_model`, e.g. the pseudo-GT reconstruction), of their
  // overlap (scene/covisibility.h). A stratum with fewer than
  // min_stratum_pairs pairs shows its count, not an AUC.
  int rotation_strata = 3;
  int overlap_strata = 3;
  std::string overlap_model;
  int min_stratum_pairs = 20;

  void Check() const;
};

struct RelposePairsOptions {
  std::string gt_model, gt_strecha, pairs, out;
  // > 0 (without `pairs`): every pair of the model's images observing at
  // least this many common 3D points (tracks through other views count), in
  // image id order; 0: every pair. Needs a model with points (--gt-model).
  int min_shared_points = 0;

  void Check() const;
};

void RunEvalRelpose(EvalRelposeOptions o);
void RunRelposePairs(const RelposePairsOptions& o);

}  // namespace sceneglue
