#include "localization/localization_eval.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "util/error.h"
#include "util/file_utils.h"
#include "util/statistics.h"
#include "util/text_lines.h"

namespace sceneglue {
namespace {

std::string Prefix(const std::string& name) {
  const size_t slash = name.rfind('/');
  return slash == std::string::npos ? "" : name.substr(0, slash);
}

}  // namespace

std::map<std::string, Rigid3d> ReadPosesFile(const std::string& path) {
  std::map<std::string, Rigid3d> poses;
  ForEachDataLine(path, "poses file", [&](const std::string& line, size_t number) {
    std::istringstream in(line);
    std::string name, extra;
    std::array<double, 4> q;
    Eigen::Vector3d t;
    SG_CHECK(in >> name >> q[0] >> q[1] >> q[2] >> q[3] >> t[0] >> t[1] >> t[2] && !(in >> extra), path, ":", number,
             ": expected 'name qw qx qy qz tx ty tz'");
    Rigid3d pose;
    try {
      pose = Rigid3d(QuaternionFromWxyz(q), t);
    } catch (const Error& e) {
      SG_THROW(path, ":", number, ": ", e.what());
    }
    SG_CHECK(poses.emplace(name, pose).second, path, ":", number, ": ", name, " listed twice");
  });
  return poses;
}

void WritePosesFile(const std::string& path, const std::vector<std::pair<std::string, Rigid3d>>& poses) {
  std::ostringstream out;
  out << std::setprecision(17);
  for (const auto& [name, pose] : poses) {
    out << name;
    for (double v : QuaternionToWxyz(pose.rotation)) out << " " << v;
    for (int k = 0; k < 3; ++k) out << " " << pose.translation[k];
    out << "\n";
  }
  const std::string text = out.str();
  WriteTextFileAtomically(path, text);
}

std::vector<PoseThreshold> ParsePoseThresholds(const std::string& text) {
  if (text == "aachen") return {{0.25, 2}, {0.5, 5}, {5, 10}};
  if (text == "inloc") return {{0.25, 10}, {0.5, 10}, {1, 10}};
  std::vector<PoseThreshold> thresholds;
  std::istringstream groups(text);
  std::string group;
  while (std::getline(groups, group, ';')) {
    PoseThreshold t;
    char comma = 0;
    std::istringstream in(group);
    SG_CHECK(in >> t.position_m >> comma >> t.rotation_deg && comma == ',' && t.position_m > 0 && t.rotation_deg > 0,
             "thresholds: '", group, "' is not 'metres,degrees' (e.g. \"0.25,2;0.5,5;5,10\", or aachen | inloc)");
    thresholds.push_back(t);
  }
  SG_CHECK(!thresholds.empty(), "thresholds: none given");
  return thresholds;
}

LocalizationEvaluation EvaluateLocalization(const std::map<std::string, Rigid3d>& estimated,
                                            const std::map<std::string, Rigid3d>& ground_truth,
                                            const std::vector<PoseThreshold>& thresholds) {
  SG_CHECK(!ground_truth.empty(), "localization evaluation: empty ground truth");
  LocalizationEvaluation result;
  result.thresholds = thresholds;
  struct Errors {
    std::vector<double> position, rotation;
  };
  std::map<std::string, Errors> groups;
  Errors all;
  for (const auto& [name, gt] : ground_truth) {
    double position = std::numeric_limits<double>::infinity(), rotation = 180.0;  // missing = failure
    const auto it = estimated.find(name);
    if (it == estimated.end()) {
      result.missing.push_back(name);
    } else {
      position = (CameraCenterInWorld(it->second) - CameraCenterInWorld(gt)).norm();
      rotation = RotationDifferenceDegrees(it->second.rotation, gt.rotation);
    }
    for (Errors* e : {&all, &groups[Prefix(name)]}) {
      e->position.push_back(position);
      e->rotation.push_back(rotation);
    }
  }
  auto summarize = [&](const std::string& prefix, const Errors& e) {
    LocalizationGroupResult g;
    g.prefix = prefix;
    g.num_queries = e.position.size();
    for (const PoseThreshold& t : thresholds) {
      size_t ok = 0;
      for (size_t i = 0; i < e.position.size(); ++i)
        ok += e.position[i] <= t.position_m && e.rotation[i] <= t.rotation_deg;
      g.recall.push_back(static_cast<double>(ok) / e.position.size());
    }
    g.median_position_error = Median(e.position);
    g.median_rotation_error_deg = Median(e.rotation);
    return g;
  };
  result.all = summarize("all", all);
  if (groups.size() > 1) {
    for (const auto& [prefix, e] : groups) result.by_prefix.push_back(summarize(prefix, e));
  }
  return result;
}

}  // namespace sceneglue
