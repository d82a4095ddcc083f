#include "eval/pose_strata.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>

#include "util/error.h"

namespace sceneglue {

double RelativeRotationDeg(const RelativePosePair& pair) {
  const Eigen::Matrix3d R = pair.T_0to1.topLeftCorner<3, 3>();
  const double cosine = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(cosine) * 180.0 / M_PI;
}

const char* StratumQuantityName(StratumQuantity quantity) {
  return quantity == StratumQuantity::kRotationDeg ? "rotation_deg" : "overlap";
}

namespace {

std::string StratumName(int index, int count, StratumQuantity quantity) {
  // For overlaps the smallest values are the widest baselines.
  const int from_narrow = quantity == StratumQuantity::kRotationDeg ? index : count - 1 - index;
  if (count == 3) {
    static const char* const kThirds[] = {"narrowest third", "middle third", "widest third"};
    return kThirds[from_narrow];
  }
  return "stratum " + std::to_string(from_narrow + 1) + " of " + std::to_string(count) + " (narrow to wide)";
}

}  // namespace

std::vector<PoseStratum> QuantileStrata(const std::vector<double>& values, int count, StratumQuantity quantity) {
  SG_CHECK(count >= 1, "pose strata: the stratum count must be >= 1, got ", count);
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<PoseStratum> strata(static_cast<size_t>(count));
  for (int s = 0; s < count; ++s) {
    PoseStratum& stratum = strata[s];
    stratum.quantity = quantity;
    stratum.name = StratumName(s, count, quantity);
    const size_t begin = order.size() * s / count, end = order.size() * (s + 1) / count;
    stratum.pairs.assign(order.begin() + begin, order.begin() + end);
    if (begin < end) {
      stratum.lo = values[order[begin]];
      stratum.hi = values[order[end - 1]];
    }
  }
  return strata;
}

std::vector<PoseStratumSummary> SummarizeStrata(const RelativePoseReport& report,
                                                const std::vector<PoseStratum>& strata,
                                                const RelativePoseEvalOptions& options, size_t min_pairs) {
  std::vector<PoseStratumSummary> out;
  for (const PoseStratum& stratum : strata) {
    std::vector<PairPoseResult> pairs;
    for (size_t i : stratum.pairs) {
      SG_CHECK(i < report.pairs.size(), "pose strata: pair index ", i, " beyond the report's ", report.pairs.size(),
               " pairs");
      pairs.push_back(report.pairs[i]);
    }
    PoseStratumSummary summary;
    summary.stratum = stratum;
    const RelativePoseReport part = SummarizeRelativePose(std::move(pairs), options);
    summary.mean_precision = part.mean_precision;
    summary.mean_matches = part.mean_matches;
    summary.has_auc = stratum.pairs.size() >= min_pairs && !stratum.pairs.empty();
    if (summary.has_auc) summary.auc_mean = part.auc_mean;
    out.push_back(std::move(summary));
  }
  return out;
}

}  // namespace sceneglue
