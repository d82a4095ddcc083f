#include "scene/camera_models.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "util/error.h"

namespace sceneglue {
namespace {

enum ModelId { kSimplePinhole = 0, kPinhole = 1, kSimpleRadial = 2, kRadial = 3, kOpenCV = 4 };

// Newton iterations for undistortion; 1e-10 in normalised units is far below
// any pixel error that matters.
constexpr int kUndistortIterations = 100;
constexpr double kUndistortTolerance = 1e-12;

struct Intrinsics {
  double fx, fy, cx, cy;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
};

Intrinsics Unpack(const Camera& camera) {
  const std::vector<double>& p = camera.params;
  switch (camera.model_id) {
    case kSimplePinhole:
      return {p[0], p[0], p[1], p[2]};
    case kPinhole:
      return {p[0], p[1], p[2], p[3]};
    case kSimpleRadial:
      return {p[0], p[0], p[1], p[2], p[3]};
    case kRadial:
      return {p[0], p[0], p[1], p[2], p[3], p[4]};
    case kOpenCV:
      return {p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]};
    default:
      SG_THROW("camera model ", camera.Model().name,
               " has no projection here (supported: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)");
  }
}

// Distortion of a normalised point (OpenCV/COLMAP radial-tangential model).
Eigen::Vector2d Distort(const Intrinsics& in, const Eigen::Vector2d& u) {
  const double r2 = u.squaredNorm();
  const double radial = 1.0 + in.k1 * r2 + in.k2 * r2 * r2;
  const double xy = u.x() * u.y();
  return {u.x() * radial + 2 * in.p1 * xy + in.p2 * (r2 + 2 * u.x() * u.x()),
          u.y() * radial + in.p1 * (r2 + 2 * u.y() * u.y()) + 2 * in.p2 * xy};
}

}  // namespace

const std::vector<CameraModelInfo>& CameraModels() {
  static const std::vector<CameraModelInfo> models = {
      {0, "SIMPLE_PINHOLE", 3, "f, cx, cy"},
      {1, "PINHOLE", 4, "fx, fy, cx, cy"},
      {2, "SIMPLE_RADIAL", 4, "f, cx, cy, k"},
      {3, "RADIAL", 5, "f, cx, cy, k1, k2"},
      {4, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2"},
      {5, "OPENCV_FISHEYE", 8, "fx, fy, cx, cy, k1, k2, k3, k4"},
      {6, "FULL_OPENCV", 12, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6"},
      {7, "FOV", 5, "fx, fy, cx, cy, omega"},
      {8, "SIMPLE_RADIAL_FISHEYE", 4, "f, cx, cy, k"},
      {9, "RADIAL_FISHEYE", 5, "f, cx, cy, k1, k2"},
      {10, "THIN_PRISM_FISHEYE", 12, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1"},
      // Added after 3.8 (read and written; projection not implemented here).
      {11, "RAD_TAN_THIN_PRISM_FISHEYE", 16, "fx, fy, cx, cy, k0, k1, k2, k3, k4, k5, p0, p1, s0, s1, s2, s3"},
      {12, "SIMPLE_DIVISION", 4, "f, cx, cy, k"},
      {13, "DIVISION", 5, "fx, fy, cx, cy, k"},
      {14, "SIMPLE_FISHEYE", 3, "f, cx, cy"},
      {15, "FISHEYE", 4, "fx, fy, cx, cy"},
      {16, "EUCM", 6, "fx, fy, cx, cy, alpha, beta"},
      {17, "EQUIRECTANGULAR", 2, "w, h"},
  };
  return models;
}

const CameraModelInfo& CameraModelByName(const std::string& name) {
  for (const CameraModelInfo& model : CameraModels()) {
    if (name == model.name) return model;
  }
  std::string known;
  for (const CameraModelInfo& model : CameraModels()) known += std::string(known.empty() ? "" : ", ") + model.name;
  SG_THROW("unknown camera model '", name, "' (known: ", known, ")");
}

const CameraModelInfo& CameraModelById(int id) {
  SG_CHECK(id >= 0 && id < static_cast<int>(CameraModels().size()), "unknown camera model id ", id, " (known: 0..",
           CameraModels().size() - 1, ", COLMAP 3.8 to 4.x)");
  return CameraModels()[id];
}

void Camera::Check(const std::string& what) const {
  const CameraModelInfo& model = CameraModelById(model_id);
  SG_CHECK(static_cast<int>(params.size()) == model.num_params, what, ": camera model ", model.name, " takes ",
           model.num_params, " parameters (", model.params, "), got ", params.size());
  SG_CHECK(width > 0 && height > 0, what, ": image size ", width, "x", height, " is not positive");
  for (double p : params) SG_CHECK(std::isfinite(p), what, ": camera parameter ", p, " is not finite");
}

bool Camera::operator==(const Camera& other) const {
  return model_id == other.model_id && width == other.width && height == other.height && params == other.params &&
         prior_focal_length == other.prior_focal_length;
}

Camera CameraWithFocalLength(uint64_t width, uint64_t height, double focal_length_px) {
  Camera camera;
  camera.model_id = kSimpleRadial;
  camera.width = width;
  camera.height = height;
  camera.params = {focal_length_px, width / 2.0, height / 2.0, 0.0};
  camera.prior_focal_length = true;
  return camera;
}

Camera DefaultCamera(uint64_t width, uint64_t height) {
  Camera camera = CameraWithFocalLength(width, height, kDefaultFocalLengthFactor * std::max(width, height));
  camera.prior_focal_length = false;
  return camera;
}

bool CameraModelSupportsProjection(int model_id) { return model_id >= kSimplePinhole && model_id <= kOpenCV; }

Eigen::Vector2d ProjectToImage(const Camera& camera, const Eigen::Vector3d& point_in_camera) {
  const Intrinsics in = Unpack(camera);
  const Eigen::Vector2d distorted = Distort(in, point_in_camera.hnormalized());
  return {in.fx * distorted.x() + in.cx, in.fy * distorted.y() + in.cy};
}

Eigen::Vector2d ImageToNormalized(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Intrinsics in = Unpack(camera);
  const Eigen::Vector2d distorted((pixel.x() - in.cx) / in.fx, (pixel.y() - in.cy) / in.fy);
  if (in.k1 == 0 && in.k2 == 0 && in.p1 == 0 && in.p2 == 0) return distorted;
  // Newton's method on Distort(u) = distorted, Jacobian by central differences.
  Eigen::Vector2d u = distorted;
  for (int iteration = 0; iteration < kUndistortIterations; ++iteration) {
    const Eigen::Vector2d residual = Distort(in, u) - distorted;
    if (residual.squaredNorm() < kUndistortTolerance * kUndistortTolerance) break;
    const double step = 1e-7 * std::max(1.0, u.norm());
    Eigen::Matrix2d jacobian;
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d delta = Eigen::Vector2d::Zero();
      delta[axis] = step;
      jacobian.col(axis) = (Distort(in, u + delta) - Distort(in, u - delta)) / (2 * step);
    }
    u -= jacobian.inverse() * residual;
  }
  return u;
}

double MeanFocalLength(const Camera& camera) {
  const Intrinsics in = Unpack(camera);
  return 0.5 * (in.fx + in.fy);
}

}  // namespace sceneglue
