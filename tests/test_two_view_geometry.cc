// colmap_bridge/geometric_verification.h's pure EstimateTwoViewGeometry on
// exact synthetic views: a general 3D scene gives F (or E with known focal
// lengths) and keeps exactly the true matches, a plane gives H, too few
// matches are degenerate.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "colmap_bridge/geometric_verification.h"
#include "geometry/rigid3d.h"
#include "tests/test_cameras.h"
#include "util/error.h"

namespace sceneglue {
namespace {

struct TwoViews {
  std::vector<Eigen::Vector2d> points0, points1;
  std::vector<FeatureMatch> matches;
  std::set<uint32_t> true_matches;  // indices into matches
};

// 200 points (in a box, or on the plane z = 6 when `planar`) seen by two
// cameras 1 m apart; the last `outliers` matches pair random keypoints.
TwoViews MakeViews(const Camera& camera, bool planar, int outliers, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Rigid3d cam0_from_world;
  const Rigid3d cam1_from_world(Eigen::Quaterniond(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY())),
                                Eigen::Vector3d(-1.0, 0.1, 0.0));
  TwoViews views;
  for (uint32_t i = 0; views.points0.size() < 200; ++i) {
    const Eigen::Vector3d p(2.5 * unit(rng), 2.0 * unit(rng), planar ? 6.0 : 6.0 + 2.0 * unit(rng));
    const Eigen::Vector2d a = ProjectToImage(camera, cam0_from_world * p);
    const Eigen::Vector2d b = ProjectToImage(camera, cam1_from_world * p);
    auto inside = [&](const Eigen::Vector2d& x) {
      return x.x() > 0 && x.y() > 0 && x.x() < camera.width && x.y() < camera.height;
    };
    if (!inside(a) || !inside(b)) continue;
    views.true_matches.insert(static_cast<uint32_t>(views.matches.size()));
    views.matches.emplace_back(i, i);
    views.points0.push_back(a);
    views.points1.push_back(b);
  }
  for (int k = 0; k < outliers; ++k) {
    views.matches.emplace_back(1000 + k, 1000 + k);
    views.points0.emplace_back(camera.width * 0.5 * (1 + unit(rng)), camera.height * 0.5 * (1 + unit(rng)));
    views.points1.emplace_back(camera.width * 0.5 * (1 + unit(rng)), camera.height * 0.5 * (1 + unit(rng)));
  }
  return views;
}

size_t CountTrue(const TwoViewGeometry& geometry, const TwoViews& views) {
  size_t n = 0;
  for (const FeatureMatch& m : geometry.inlier_matches) n += m.first < 1000;
  return n;
}

TEST(TwoViewGeometry, GeneralSceneIsUncalibratedAndKeepsTheTrueMatches) {
  const Camera camera = testing::PinholeCamera(1, 640, 480, 500, 500);
  const TwoViews views = MakeViews(camera, /*planar=*/false, /*outliers=*/60, 1);
  const TwoViewGeometry g =
      EstimateTwoViewGeometry(camera, camera, views.points0, views.points1, views.matches, RobustVerificationOptions{});
  EXPECT_EQ(g.config, TwoViewConfig::kUncalibrated);
  EXPECT_GE(CountTrue(g, views), views.true_matches.size() * 98 / 100);
  EXPECT_LE(g.inlier_matches.size() - CountTrue(g, views), 3u) << "random matches rarely fit the epipolar geometry";
}

TEST(TwoViewGeometry, KnownFocalLengthsGiveTheEssentialMatrix) {
  Camera camera = testing::PinholeCamera(1, 640, 480, 500, 500);
  camera.prior_focal_length = true;
  const TwoViews views = MakeViews(camera, false, 40, 2);
  RobustVerificationOptions options;
  options.use_essential = true;
  const TwoViewGeometry g =
      EstimateTwoViewGeometry(camera, camera, views.points0, views.points1, views.matches, options);
  EXPECT_EQ(g.config, TwoViewConfig::kCalibrated);
  EXPECT_GE(CountTrue(g, views), views.true_matches.size() * 98 / 100);
  EXPECT_GT(g.E.norm(), 0.0);
}

TEST(TwoViewGeometry, APlaneIsPlanarAndTooFewMatchesAreDegenerate) {
  const Camera camera = testing::PinholeCamera(1, 640, 480, 500, 500);
  const TwoViews plane = MakeViews(camera, /*planar=*/true, 30, 3);
  const TwoViewGeometry g =
      EstimateTwoViewGeometry(camera, camera, plane.points0, plane.points1, plane.matches, RobustVerificationOptions{});
  EXPECT_EQ(g.config, TwoViewConfig::kPlanarOrPanoramic);
  EXPECT_GE(CountTrue(g, plane), plane.true_matches.size() * 98 / 100);

  const std::vector<FeatureMatch> few(plane.matches.begin(), plane.matches.begin() + 10);
  const std::vector<Eigen::Vector2d> p0(plane.points0.begin(), plane.points0.begin() + 10);
  const std::vector<Eigen::Vector2d> p1(plane.points1.begin(), plane.points1.begin() + 10);
  const TwoViewGeometry d = EstimateTwoViewGeometry(camera, camera, p0, p1, few, RobustVerificationOptions{});
  EXPECT_EQ(d.config, TwoViewConfig::kDegenerate);
  EXPECT_TRUE(d.inlier_matches.empty());

  EXPECT_THROW(EstimateTwoViewGeometry(camera, camera, p0, plane.points1, few, RobustVerificationOptions{}), Error);
}

}  // namespace
}  // namespace sceneglue
