#include "geometry/rigid3d.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/SVD>

#include "util/error.h"

namespace sceneglue {

Eigen::Quaterniond NormalizedQuaternion(const Eigen::Quaterniond& q) {
  // A few ulps of |q|^2 - 1: renormalising could change the last bit only.
  constexpr double kUnitTolerance = 8 * std::numeric_limits<double>::epsilon();
  if (std::abs(q.squaredNorm() - 1.0) <= kUnitTolerance) return q;
  return q.normalized();
}

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inverse_rotation = rotation.conjugate();
  return Rigid3d(inverse_rotation, -(inverse_rotation * translation));
}

Rigid3d operator*(const Rigid3d& a_from_b, const Rigid3d& b_from_c) {
  return Rigid3d(a_from_b.rotation * b_from_c.rotation,
                 a_from_b.rotation * b_from_c.translation + a_from_b.translation);
}

Eigen::Matrix3d CrossProductMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Vector3d CameraCenterInWorld(const Rigid3d& cam_from_world) { return cam_from_world.Inverse().translation; }

Eigen::Quaterniond QuaternionFromWxyz(const std::array<double, 4>& wxyz) {
  Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  SG_CHECK(q.norm() > 0, "quaternion (w, x, y, z) = (0, 0, 0, 0) is not a rotation");
  return NormalizedQuaternion(q);
}

std::array<double, 4> QuaternionToWxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

double RotationDifferenceDegrees(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // atan2 of the relative rotation's vector and scalar parts: exact near 0,
  // where acos(w) loses half the digits.
  const Eigen::Quaterniond relative = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(relative.vec().norm(), std::abs(relative.w())) * 180.0 / M_PI;
}

Rigid3d Sim3d::TransformPose(const Rigid3d& cam_from_world) const {
  // x_cam = R_c x_w + t_c with x_w = (R_s^T (x_new - t_s)) / s
  //       = (R_c R_s^T / s) x_new + t_c - R_c R_s^T t_s / s; rescale by s.
  const Eigen::Quaterniond rotation_new = cam_from_world.rotation * rotation.conjugate();
  const Eigen::Vector3d translation_new = scale * cam_from_world.translation - rotation_new * translation;
  return Rigid3d(rotation_new, translation_new);
}

Sim3d EstimateSim3d(const std::vector<Eigen::Vector3d>& points_a, const std::vector<Eigen::Vector3d>& points_b) {
  SG_CHECK(points_a.size() == points_b.size(), "similarity estimation: ", points_a.size(), " source points but ",
           points_b.size(), " target points");
  SG_CHECK(points_a.size() >= 3, "similarity estimation needs >= 3 correspondences, got ", points_a.size());
  Eigen::Matrix3Xd a(3, points_a.size()), b(3, points_b.size());
  for (size_t i = 0; i < points_a.size(); ++i) {
    a.col(i) = points_a[i];
    b.col(i) = points_b[i];
  }
  const Eigen::Vector3d centered_extent = (a.colwise() - a.rowwise().mean()).rowwise().norm();
  SG_CHECK(centered_extent.norm() > 0, "similarity estimation: all source points coincide");
  const Eigen::Matrix4d transform = Eigen::umeyama(a, b, /*with_scaling=*/true);
  Sim3d sim;
  const Eigen::Matrix3d scaled_rotation = transform.topLeftCorner<3, 3>();
  sim.scale = std::cbrt(scaled_rotation.determinant());
  SG_CHECK(std::isfinite(sim.scale) && sim.scale > 0,
           "similarity estimation: degenerate configuration (collinear points?)");
  sim.rotation = Eigen::Quaterniond(scaled_rotation / sim.scale).normalized();
  sim.translation = transform.topRightCorner<3, 1>();
  return sim;
}

}  // namespace sceneglue
