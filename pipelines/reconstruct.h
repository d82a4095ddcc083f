// The reconstruction step: COLMAP's (incremental or hierarchical) mapper on a
// verified database; the models appear in `out` complete or not at all.
#pragma once

#include <string>
#include <vector>

#include "colmap_bridge/colmap_runner.h"
#include "pipelines/option_vocabulary.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct ReconstructOptions {
  std::string database, images;
  std::string out;  // models out/0, out/1, ...
  MapperKind mapper = MapperKind::kIncremental;
  bool refine_intrinsics = true;  // false: focal length and distortion fixed in bundle adjustment

  void Check() const;
};

struct ReconstructedModel {
  std::string path;
  ModelStatistics statistics;
};

struct ReconstructSummary {
  std::vector<ReconstructedModel> models;  // in COLMAP's order
  int best = -1;                           // most registered images; -1: no model
};

ReconstructSummary RunReconstruct(const ReconstructOptions& options, const ColmapRunner& colmap);

// The models already in `out` (a finished step, for resumed pipelines).
ReconstructSummary ReadReconstructSummary(const std::string& out);

}  // namespace sceneglue
