// P3P and RANSAC + refinement on synthetic correspondences with known poses.
#include <gtest/gtest.h>

#include <random>

#include "localization/absolute_pose.h"
#include "localization/p3p.h"

namespace sceneglue {
namespace {

Rigid3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
  return Rigid3d(q, Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3);
}

TEST(P3P, FindsTheTruePoseAmongAllSolutions) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  int found = 0, trials = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Rigid3d truth = RandomPose(rng);
    Eigen::Vector3d points[3], bearings[3];
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d in_camera(u(rng) * 2, u(rng) * 2, 2 + 4 * (u(rng) + 1));
      points[i] = truth.Inverse() * in_camera;
      bearings[i] = in_camera.normalized();
    }
    // Skip near-collinear triangles, where the true pose is ill-conditioned.
    if ((points[1] - points[0]).cross(points[2] - points[0]).norm() < 0.05) continue;
    ++trials;
    const std::vector<Rigid3d> solutions = SolveP3P(bearings, points);
    ASSERT_LE(solutions.size(), 4u);
    for (const Rigid3d& s : solutions) {
      for (int i = 0; i < 3; ++i) EXPECT_LT(((s * points[i]).normalized() - bearings[i]).norm(), 1e-6);
    }
    for (const Rigid3d& s : solutions) {
      if (RotationDifferenceDegrees(s.rotation, truth.rotation) < 1e-7 &&
          (s.translation - truth.translation).norm() < 1e-9) {
        ++found;
        break;
      }
    }
  }
  EXPECT_GE(found, trials * 999 / 1000) << found << " of " << trials;
}

TEST(P3P, DegenerateInputsDoNotCrash) {
  const Eigen::Vector3d same[3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  const Eigen::Vector3d collinear[3] = {{0, 0, 5}, {1, 0, 5}, {2, 0, 5}};
  const Eigen::Vector3d bearings[3] = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.2, 0, 1).normalized(),
                                       Eigen::Vector3d(0.4, 0, 1).normalized()};
  EXPECT_TRUE(SolveP3P(bearings, same).empty());
  SolveP3P(bearings, collinear);  // any result, no crash
  SolveP3P(same, collinear);
  const Eigen::Vector3d zero[3] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EXPECT_TRUE(SolveP3P(zero, collinear).empty());
}

TEST(AbsolutePose, RansacWithHalfOutliersAndPixelNoise) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0.0, 1.0);
  Camera camera;
  camera.model_id = CameraModelByName("SIMPLE_RADIAL").id;
  camera.width = 1600;
  camera.height = 1200;
  camera.params = {1400, 800, 600, -0.05};
  // A 10 m scene seen from ~8 m.
  const Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1, 0.1).normalized())),
                      Eigen::Vector3d(0.5, -0.2, 8.0));
  std::vector<Eigen::Vector2d> points2D;
  std::vector<Eigen::Vector3d> points3D;
  while (points2D.size() < 400) {
    const Eigen::Vector3d world(5 * u(rng), 5 * u(rng), 5 * u(rng));
    const Eigen::Vector3d in_camera = truth * world;
    if (in_camera.z() < 1) continue;
    Eigen::Vector2d pixel = ProjectToImage(camera, in_camera);
    if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > camera.width || pixel.y() > camera.height) continue;
    if (points2D.size() % 2 == 0) {
      pixel += Eigen::Vector2d(noise(rng), noise(rng));
    } else {
      pixel = Eigen::Vector2d((u(rng) + 1) * 800, (u(rng) + 1) * 600);  // outlier
    }
    points2D.push_back(pixel);
    points3D.push_back(world);
  }
  AbsolutePoseOptions options;
  Rigid3d estimate;
  const AbsolutePoseStats stats = EstimateAbsolutePose(camera, points2D, points3D, options, &estimate);
  ASSERT_TRUE(stats.success);
  EXPECT_GE(stats.num_inliers, 195u);
  EXPECT_LE(stats.num_inliers, 230u);  // a few outliers fall within 12 px by chance
  EXPECT_GT(stats.iterations, 0u);
  EXPECT_LT(RotationDifferenceDegrees(estimate.rotation, truth.rotation), 0.1);
  EXPECT_LT((CameraCenterInWorld(estimate) - CameraCenterInWorld(truth)).norm(), 0.01);
  // Too few correspondences: no pose, no crash.
  Rigid3d untouched;
  const AbsolutePoseStats few =
      EstimateAbsolutePose(camera, {points2D[0], points2D[2]}, {points3D[0], points3D[2]}, options, &untouched);
  EXPECT_FALSE(few.success);
}

}  // namespace
}  // namespace sceneglue
