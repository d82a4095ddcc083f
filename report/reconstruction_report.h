// The report's view of a sparse model: cameras (for the 3D view), a bounded
// subsample of the coloured points, per-image observations and reprojection
// errors, and the track-length and reprojection-error histograms.
#pragma once

#include <cstddef>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "report/report_page.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct ImageModelStats {
  size_t observations = 0;           // points2D with a 3D point
  double reprojection_error_px = 0;  // mean over them (0 when none or the camera does not project)
};

// By image name, registered images only.
std::map<std::string, ImageModelStats> ComputeImageModelStats(const Reconstruction& model);

// {"cameras": [{name, center [3], cam_from_world_rotation [9] row-major,
// width, height, focal, observations, reprojection_error_px}],
//  "points": {total, shown, xyz [3*shown], rgb [3*shown]},
//  "histograms": [track length, point reprojection error]}
nlohmann::json DescribeReconstruction(const Reconstruction& model, const std::map<std::string, ImageModelStats>& stats,
                                      const ReportLimits& limits);

}  // namespace sceneglue
