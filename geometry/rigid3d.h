// Rigid and similarity transforms, named by direction (`cam_from_world`
// maps a point in world coordinates into camera coordinates).
//
// Quaternion convention: Eigen stores (x, y, z, w); COLMAP files, HLoc
// submissions and the databases write (w, x, y, z). The two converters below
// are the only place that order is handled.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sceneglue {

// `q` normalised, but returned bit for bit when it is already unit to double
// precision, so poses read from a file and written back keep their bytes.
Eigen::Quaterniond NormalizedQuaternion(const Eigen::Quaterniond& q);

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& r, const Eigen::Vector3d& t) : rotation(NormalizedQuaternion(r)), translation(t) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return rotation * point + translation; }
  Rigid3d Inverse() const;
};

// a_from_c = a_from_b * b_from_c.
Rigid3d operator*(const Rigid3d& a_from_b, const Rigid3d& b_from_c);

// [v]_x: the matrix with [v]_x w = v x w (essential matrices E = [t]_x R).
Eigen::Matrix3d CrossProductMatrix(const Eigen::Vector3d& v);

// The camera centre in world coordinates of a `cam_from_world` pose.
Eigen::Vector3d CameraCenterInWorld(const Rigid3d& cam_from_world);

// (w, x, y, z) <-> Eigen quaternion (normalised on the way in).
Eigen::Quaterniond QuaternionFromWxyz(const std::array<double, 4>& wxyz);
std::array<double, 4> QuaternionToWxyz(const Eigen::Quaterniond& q);

// Angle of the rotation a^-1 b in degrees, in [0, 180].
double RotationDifferenceDegrees(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// x_b = scale * R * x_a + t.
struct Sim3d {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return scale * (rotation * point) + translation; }
  // The pose of a camera after the world moved by this similarity:
  // new_cam_from_world = cam_from_world * (this)^-1, with the scale taken out of t.
  Rigid3d TransformPose(const Rigid3d& cam_from_world) const;
};

// Least-squares similarity b_from_a mapping `points_a` onto `points_b`
// (Umeyama). Needs >= 3 non-collinear correspondences; throws Error otherwise.
Sim3d EstimateSim3d(const std::vector<Eigen::Vector3d>& points_a, const std::vector<Eigen::Vector3d>& points_b);

}  // namespace sceneglue
