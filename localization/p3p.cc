#include "localization/p3p.h"

#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace sceneglue {
namespace {

using Poly = std::vector<double>;  // coefficients, lowest degree first

Poly Multiply(const Poly& a, const Poly& b) {
  Poly out(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

Poly Add(Poly a, const Poly& b, double scale = 1.0) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (size_t i = 0; i < b.size(); ++i) a[i] += scale * b[i];
  return a;
}

double Evaluate(const Poly& p, double x) {
  double value = 0;
  for (size_t i = p.size(); i-- > 0;) value = value * x + p[i];
  return value;
}

// Real roots of a polynomial of degree <= 4 (companion-matrix eigenvalues,
// polished by Newton steps on the polynomial itself).
std::vector<double> RealRoots(Poly p) {
  while (!p.empty() && std::abs(p.back()) < 1e-14 * (1 + std::abs(p.front()))) p.pop_back();
  const int degree = static_cast<int>(p.size()) - 1;
  std::vector<double> roots;
  if (degree < 1) return roots;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(degree, degree);
  for (int i = 0; i < degree; ++i) companion(0, i) = -p[degree - 1 - i] / p[degree];
  for (int i = 1; i < degree; ++i) companion(i, i - 1) = 1.0;
  const Eigen::VectorXcd eigenvalues = companion.eigenvalues();
  Poly derivative(degree);
  for (int i = 1; i <= degree; ++i) derivative[i - 1] = i * p[i];
  for (int i = 0; i < degree; ++i) {
    const std::complex<double> z = eigenvalues[i];
    // Near-double roots come out as complex pairs with small imaginary parts:
    // keep them; the pose check below rejects what is not a solution.
    if (std::abs(z.imag()) > 1e-3 * std::max(1.0, std::abs(z.real()))) continue;
    double x = z.real();
    for (int step = 0; step < 8; ++step) {
      const double d = Evaluate(derivative, x);
      if (std::abs(d) < 1e-300) break;
      const double dx = Evaluate(p, x) / d;
      x -= dx;
      if (std::abs(dx) < 1e-16 * std::max(1.0, std::abs(x))) break;
    }
    roots.push_back(x);
  }
  return roots;
}

// Exact rigid transform from three camera-frame points to their world points.
Rigid3d AlignThreePoints(const std::array<Eigen::Vector3d, 3>& in_camera, const Eigen::Vector3d points[3]) {
  Eigen::Matrix3d world, camera;
  for (int i = 0; i < 3; ++i) {
    world.col(i) = points[i];
    camera.col(i) = in_camera[i];
  }
  const Eigen::Matrix4d cam_from_world = Eigen::umeyama(world, camera, /*with_scaling=*/false);
  return Rigid3d(Eigen::Quaterniond(Eigen::Matrix3d(cam_from_world.topLeftCorner<3, 3>())),
                 cam_from_world.topRightCorner<3, 1>());
}

}  // namespace

std::vector<Rigid3d> SolveP3P(const Eigen::Vector3d bearings_in[3], const Eigen::Vector3d points[3]) {
  std::vector<Rigid3d> solutions;
  Eigen::Vector3d f[3];
  for (int i = 0; i < 3; ++i) {
    const double norm = bearings_in[i].norm();
    if (!(norm > 0)) return solutions;
    f[i] = bearings_in[i] / norm;
  }
  // Sides of the world triangle and the cosines of the viewing angles between rays.
  const double a2 = (points[1] - points[2]).squaredNorm();  // opposite ray 0
  const double b2 = (points[0] - points[2]).squaredNorm();  // opposite ray 1
  const double c2 = (points[0] - points[1]).squaredNorm();  // opposite ray 2
  const double ca = f[1].dot(f[2]), cb = f[0].dot(f[2]), cg = f[0].dot(f[1]);
  const double scale = std::max({a2, b2, c2});
  if (!(scale > 0) || std::min({a2, b2, c2}) < 1e-12 * scale) return solutions;
  // Depths s1, s2 = u s1, s3 = v s1:
  //   s1^2 (u^2 + v^2 - 2 u v ca) = a2,  s1^2 (1 + v^2 - 2 v cb) = b2,  s1^2 (1 + u^2 - 2 u cg) = c2.
  // Eliminating s1 and the u^2 terms gives u = N(v) / D(v); substituting into
  //   b2 u^2 - 2 b2 cg u + b2 - c2 (1 + v^2 - 2 v cb) = 0
  // gives the quartic  b2 N^2 - 2 b2 cg N D + (b2 - c2 q(v)) D^2 = 0.
  const Poly q = {1.0, -2.0 * cb, 1.0};                   // 1 - 2 cb v + v^2
  const Poly N = Add(Poly{-b2, 0.0, b2}, q, -(a2 - c2));  // b2 v^2 - b2 - (a2 - c2) q
  const Poly D = {-2.0 * b2 * cg, 2.0 * b2 * ca};         // 2 b2 (ca v - cg)
  const Poly quartic =
      Add(Add(Multiply(N, N), Multiply(N, D), -2.0 * cg), Multiply(Add(Poly{1.0}, q, -c2 / b2), Multiply(D, D)));
  for (const double v : RealRoots(quartic)) {
    const double d = Evaluate(D, v);
    if (std::abs(d) < 1e-12 * b2) continue;
    const double u = Evaluate(N, v) / d;
    const double qv = Evaluate(q, v);
    if (!(u > 0 && v > 0 && qv > 0)) continue;
    Eigen::Vector3d s(std::sqrt(b2 / qv), 0, 0);
    s[1] = u * s[0];
    s[2] = v * s[0];
    // Newton steps on the three law-of-cosines equations: the quartic's
    // conditioning limits the root, the original equations do not.
    for (int step = 0; step < 5; ++step) {
      const Eigen::Vector3d residual(s[1] * s[1] + s[2] * s[2] - 2 * s[1] * s[2] * ca - a2,
                                     s[0] * s[0] + s[2] * s[2] - 2 * s[0] * s[2] * cb - b2,
                                     s[0] * s[0] + s[1] * s[1] - 2 * s[0] * s[1] * cg - c2);
      Eigen::Matrix3d jacobian;
      jacobian << 0, 2 * s[1] - 2 * s[2] * ca, 2 * s[2] - 2 * s[1] * ca,  //
          2 * s[0] - 2 * s[2] * cb, 0, 2 * s[2] - 2 * s[0] * cb,          //
          2 * s[0] - 2 * s[1] * cg, 2 * s[1] - 2 * s[0] * cg, 0;
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(jacobian);
      if (!lu.isInvertible()) break;
      s -= lu.solve(residual);
    }
    if (!(s.minCoeff() > 0)) continue;
    const std::array<Eigen::Vector3d, 3> in_camera = {s[0] * f[0], s[1] * f[1], s[2] * f[2]};
    const Rigid3d pose = AlignThreePoints(in_camera, points);
    // Keep only solutions that reproduce the geometry (rejects spurious roots).
    bool valid = true;
    for (int i = 0; i < 3 && valid; ++i) {
      const Eigen::Vector3d p = pose * points[i];
      valid = p.z() > 0 && (p.normalized() - f[i]).norm() < 1e-6;
    }
    if (valid) solutions.push_back(pose);
  }
  return solutions;
}

}  // namespace sceneglue
