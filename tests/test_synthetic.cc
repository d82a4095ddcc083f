// Synthetic scenes and homographies: determinism, and the pixel convention of
// the warp (pixel centres at integers, p1 ~ H p0).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic/random_homography.h"
#include "synthetic/textured_scene.h"
#include "util/error.h"

namespace sceneglue {
namespace {

TEST(TexturedScene, IsDeterministicPerSeedAndTextured) {
  TexturedSceneOptions options;
  const cv::Mat a = RenderTexturedScene(options, 3);
  const cv::Mat b = RenderTexturedScene(options, 3);
  const cv::Mat c = RenderTexturedScene(options, 4);
  ASSERT_EQ(a.size(), cv::Size(640, 480));
  ASSERT_EQ(a.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1) / a.total(), 10.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_GT(stddev[0], 30.0);  // contrast for features to find
  options.width = 4;
  EXPECT_THROW(RenderTexturedScene(options, 1), Error);
}

TEST(RandomHomography, StaysWithinItsBoundsAndInverts) {
  std::mt19937_64 rng(11);
  HomographySamplerOptions options;
  for (int trial = 0; trial < 50; ++trial) {
    const cv::Matx33d h = SampleHomography(options, 640, 480, rng);
    EXPECT_NEAR(h(2, 2), 1.0, 1e-12);
    const cv::Point2d center = ApplyHomography(h, {320, 240});
    // The centre moves at most by translation + perspective + scale effects.
    EXPECT_LT(std::abs(center.x - 320), 0.4 * 640);
    EXPECT_LT(std::abs(center.y - 240), 0.4 * 480);
    const cv::Point2d p(123.25, 77.5);
    const cv::Point2d back = ApplyHomography(h.inv(), ApplyHomography(h, p));
    EXPECT_NEAR(back.x, p.x, 1e-9);
    EXPECT_NEAR(back.y, p.y, 1e-9);
  }
  options.min_scale = 2.0;
  EXPECT_THROW(SampleHomography(options, 640, 480, rng), Error);
}

TEST(RandomHomography, WarpFollowsThePixelCentreConvention) {
  // image0(x, y) = x + 2y (linear, so bilinear sampling is exact);
  // then image1(p1) must equal image0(H^-1 p1) at integer pixel centres.
  cv::Mat image0(200, 300, CV_32F);
  for (int y = 0; y < image0.rows; ++y)
    for (int x = 0; x < image0.cols; ++x) image0.at<float>(y, x) = static_cast<float>(x + 2 * y);
  const cv::Matx33d h(1.0, 0.0, 10.5, 0.0, 1.0, -4.25, 0.0, 0.0, 1.0);  // pure sub-pixel shift
  const cv::Mat image1 = WarpImage(image0, h, 300, 200);
  for (const cv::Point p : {cv::Point(50, 60), cv::Point(100, 20), cv::Point(250, 150)}) {
    const cv::Point2d source = ApplyHomography(h.inv(), cv::Point2d(p.x, p.y));
    EXPECT_NEAR(image1.at<float>(p), source.x + 2 * source.y, 1e-2) << p;
  }
}

}  // namespace
}  // namespace sceneglue

namespace sceneglue {
namespace {

// The rotation / scale samplers of `eval homography` (issue #26): a rotation
// magnitude in [min, max] of either sign, a scale in [min, max], nothing else.
TEST(RandomHomography, MinimumRotationAndScaleRangesHold) {
  HomographySamplerOptions o;
  o.max_perspective = 0;
  o.max_translation = 0;
  o.min_rotation_deg = 45;
  o.max_rotation_deg = 180;
  o.min_scale = 0.2;
  o.max_scale = 0.9;
  std::mt19937_64 rng(7);
  int negative = 0;
  for (int i = 0; i < 200; ++i) {
    const cv::Matx33d h = SampleHomography(o, 640, 480, rng);
    const double angle = std::atan2(h(1, 0), h(0, 0)) * 180.0 / CV_PI;
    const double scale = std::sqrt(h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0));
    EXPECT_GE(std::abs(angle), 45.0 - 1e-6);
    EXPECT_LE(std::abs(angle), 180.0 + 1e-6);
    EXPECT_GE(scale, 0.2 - 1e-6);
    EXPECT_LE(scale, 0.9 + 1e-6);
    negative += angle < 0;
  }
  EXPECT_GT(negative, 50);
  EXPECT_LT(negative, 150);
  o.min_rotation_deg = 200;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace sceneglue
