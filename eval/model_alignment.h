// Comparing a reconstruction with ground-truth camera poses: align the model
// to the GT with the similarity that best maps its camera centres onto the GT
// centres (Umeyama, least squares), then measure each camera's position and
// rotation error.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "geometry/rigid3d.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct CameraError {
  std::string name;
  double position_error = 0;  // GT units (metres)
  double rotation_error_deg = 0;
};

struct ModelAlignment {
  Sim3d gt_from_model;
  std::vector<CameraError> errors;  // registered images that have GT, by name
  size_t num_gt_images = 0;
  double max_position_error = 0, median_position_error = 0;
  double max_rotation_error_deg = 0, median_rotation_error_deg = 0;
};

// Needs >= 3 registered images with GT; throws Error otherwise.
ModelAlignment AlignModelToGroundTruth(const Reconstruction& model,
                                       const std::map<std::string, Rigid3d>& gt_cam_from_world);

}  // namespace sceneglue
