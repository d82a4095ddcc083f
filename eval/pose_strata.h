// Difficulty strata of a relative-pose evaluation: pairs grouped by the GT
// relative rotation between their views (quantile strata, e.g. terciles of a
// scene) or by their GT overlap, each summarised like the whole (AUC@t,
// precision, matches per pair). A stratum with fewer than `min_pairs` pairs
// reports its count only: its AUC would be noise.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eval/relative_pose_eval.h"
#include "eval/relpose_pairs.h"

namespace sceneglue {

// The angle in degrees of the GT rotation cam1_from_cam0 of a pair.
double RelativeRotationDeg(const RelativePosePair& pair);

enum class StratumQuantity { kRotationDeg, kOverlap };
const char* StratumQuantityName(StratumQuantity quantity);

struct PoseStratum {
  StratumQuantity quantity = StratumQuantity::kRotationDeg;
  std::string name;           // "narrowest third", ...
  double lo = 0, hi = 0;      // the quantity's range over the stratum's pairs (inclusive)
  std::vector<size_t> pairs;  // indices into the evaluated pairs
};

// `count` strata of (near) equal size by the rank of `values` (ties by index):
// stratum 0 holds the smallest values. count == 3 names them
// narrowest / middle / widest third for rotations (for overlaps: the smallest
// overlap is the widest). Needs count >= 1.
std::vector<PoseStratum> QuantileStrata(const std::vector<double>& values, int count, StratumQuantity quantity);

struct PoseStratumSummary {
  PoseStratum stratum;
  bool has_auc = false;          // pairs.size() >= min_pairs
  std::vector<double> auc_mean;  // [threshold] (empty without has_auc)
  double mean_precision = 0, mean_matches = 0;
};

// Summaries of `report.pairs` restricted to each stratum.
std::vector<PoseStratumSummary> SummarizeStrata(const RelativePoseReport& report,
                                                const std::vector<PoseStratum>& strata,
                                                const RelativePoseEvalOptions& options, size_t min_pairs);

}  // namespace sceneglue
