// The report's view of a localization run (`localize` / `localize-inloc`):
// one row per query of its `_logs.json` (status, inliers, RANSAC), the pose
// from the poses file, the error against GT poses where given, and an inlier
// picture where the query's features, matches and intrinsics are given.
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "geometry/rigid3d.h"
#include "report/report_page.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct LocalizationReportInput {
  std::string poses, logs;  // the poses file and its _logs.json (default: poses + "_logs.json")
  const Reconstruction* reference = nullptr;
  // GT cam_from_world per query; with gt_model the reference is first aligned
  // to it (the similarity of the common images' centres).
  std::string gt, gt_model;
  // Inlier pictures (all four needed): localize's --queries, --pairs,
  // --features, --matches, and the folder the query names are relative to.
  std::string queries, pairs, features, matches, query_images;
  double threshold_px = 12.0;  // reprojection error of an inlier (localize's --threshold)
};

// {"queries": [{name, success, retrieved, matches, correspondences_2d3d,
// inliers, ransac_iterations, pose [7], position_error_m, rotation_error_deg,
// picture}], "summary": [...]} ; throws Error naming the file on bad input.
nlohmann::json DescribeLocalization(const LocalizationReportInput& input, const ReportLimits& limits,
                                    std::vector<std::string>& notes);

}  // namespace sceneglue
