// Cameras for tests that build models or databases by hand.
#pragma once

#include <cstdint>

#include "scene/camera_models.h"

namespace sceneglue::testing {

inline Camera PinholeCamera(uint32_t camera_id, uint64_t width, uint64_t height, double fx, double fy) {
  Camera camera;
  camera.camera_id = camera_id;
  camera.model_id = CameraModelByName("PINHOLE").id;
  camera.width = width;
  camera.height = height;
  camera.params = {fx, fy, width / 2.0, height / 2.0};
  return camera;
}

}  // namespace sceneglue::testing
