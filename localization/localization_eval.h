// Pose files ('name qw qx qy qz tx ty tz', cam_from_world, the benchmark
// submission format) and the local evaluation of estimated against GT poses:
// recall at (metres, degrees) thresholds, median errors, a breakdown by name
// prefix, and the queries missing from the estimate.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "geometry/rigid3d.h"

namespace sceneglue {

// Throws Error naming the file and line; a repeated name is an error.
std::map<std::string, Rigid3d> ReadPosesFile(const std::string& path);
// Atomic; names in the given order.
void WritePosesFile(const std::string& path, const std::vector<std::pair<std::string, Rigid3d>>& poses);

struct PoseThreshold {
  double position_m;
  double rotation_deg;
};
// "aachen" (0.25,2;0.5,5;5,10), "inloc" (0.25,10;0.5,10;1,10) or "m,deg;m,deg;...".
std::vector<PoseThreshold> ParsePoseThresholds(const std::string& text);

struct LocalizationGroupResult {
  std::string prefix;  // the names' parent folder ("" when none)
  size_t num_queries = 0;
  std::vector<double> recall;  // per threshold, in [0, 1]
  double median_position_error = 0, median_rotation_error_deg = 0;
};

struct LocalizationEvaluation {
  std::vector<PoseThreshold> thresholds;
  LocalizationGroupResult all;
  std::vector<LocalizationGroupResult> by_prefix;
  std::vector<std::string> missing;  // GT queries without an estimate (counted as failures)
};

LocalizationEvaluation EvaluateLocalization(const std::map<std::string, Rigid3d>& estimated,
                                            const std::map<std::string, Rigid3d>& ground_truth,
                                            const std::vector<PoseThreshold>& thresholds);

}  // namespace sceneglue
