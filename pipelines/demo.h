// `sceneglue demo` as a function: the main job on an embedded synthetic scene.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pipelines/option_vocabulary.h"

namespace sceneglue {

struct DemoOptions {
  std::string out = "sceneglue_demo";
  int num_images = 12;
  int num_queries = 4;
  uint64_t seed = 1;
  MatcherKind matcher = MatcherKind::kSceneGlue;
  int max_keypoints = 2048;
  std::string colmap;
  bool report = true;  // write OUT/report.html (pipelines/report.h)

  void Check() const;
};

struct DemoSummary {
  size_t registered_images = 0, points3D = 0;
  double median_position_error_m = 0, median_rotation_error_deg = 0;  // after alignment to the true cameras
  std::vector<double> query_recall_aachen;                            // per Aachen threshold; empty without queries
};

DemoSummary RunDemo(const DemoOptions& o);

}  // namespace sceneglue
