// `sceneglue triangulate` as a function: 3D points for a model with known poses.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "pipelines/option_vocabulary.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct TriangulateOptions {
  std::string reference, images, pairs, features, matches, out, colmap;
  VerificationMethod verification = VerificationMethod::kPoses;  // poses | colmap | none
  double max_error = 4.0;

  void Check() const;
};

struct TriangulateSummary {
  std::string model_dir;  // OUT/model
  ModelStatistics model;
};

TriangulateSummary RunTriangulate(const TriangulateOptions& o);

}  // namespace sceneglue
