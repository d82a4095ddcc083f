// COLMAP camera models: ids, names, parameter layout, projection and
// unprojection, and the defaults COLMAP gives a camera without intrinsics.
//
// Pixel convention: COLMAP's (the top-left pixel's centre is (0.5, 0.5)).
// Conversion from the project's convention lives in pixel_convention.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sceneglue {

// COLMAP's sensor type of a camera in rigs and frames (3.12+; IMU = 1).
constexpr int kSensorCamera = 0;

struct CameraModelInfo {
  int id;
  const char* name;
  int num_params;
  const char* params;  // parameter names, for messages
};

// All models COLMAP knows up to 4.x: 0..10 exist since 3.8, 11..17 came later.
constexpr int kLastColmap38CameraModelId = 10;
const std::vector<CameraModelInfo>& CameraModels();
// Throw Error listing the known models when unknown.
const CameraModelInfo& CameraModelByName(const std::string& name);
const CameraModelInfo& CameraModelById(int id);

struct Camera {
  uint32_t camera_id = 0;
  int model_id = 0;
  uint64_t width = 0;
  uint64_t height = 0;
  std::vector<double> params;
  bool prior_focal_length = false;  // true when the focal length is known (given or from EXIF)

  const CameraModelInfo& Model() const { return CameraModelById(model_id); }
  // Throws Error naming `what` when the parameter count does not fit the model.
  void Check(const std::string& what) const;
  bool operator==(const Camera& other) const;
};

// COLMAP's default camera for an image without known intrinsics:
// SIMPLE_RADIAL, f = 1.2 * max(W, H), principal point at the image centre, k = 0.
constexpr double kDefaultFocalLengthFactor = 1.2;
Camera DefaultCamera(uint64_t width, uint64_t height);
// Same model with a known focal length in pixels (e.g. from EXIF).
Camera CameraWithFocalLength(uint64_t width, uint64_t height, double focal_length_px);

// Models whose projection and unprojection are implemented below (the ones
// of HLoc query lists): SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV.
bool CameraModelSupportsProjection(int model_id);

// Camera coordinates (z > 0) -> pixel (COLMAP convention), with distortion.
Eigen::Vector2d ProjectToImage(const Camera& camera, const Eigen::Vector3d& point_in_camera);
// Pixel -> normalised image plane (x/z, y/z), undistorting iteratively.
Eigen::Vector2d ImageToNormalized(const Camera& camera, const Eigen::Vector2d& pixel);
// Mean focal length in pixels (for converting pixel thresholds).
double MeanFocalLength(const Camera& camera);

}  // namespace sceneglue
