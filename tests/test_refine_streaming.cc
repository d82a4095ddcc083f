// Keypoint refinement with the images loaded one at a time (issue #27's
// scale clause): each observation keeps a window of its image, and a track is
// refined once its last image is loaded.
#include <gtest/gtest.h>

#include <ceres/cubic_interpolation.h>

#include <opencv2/imgproc.hpp>

#include <random>

#include "pipelines/bench_refine.h"
#include "refine/bicubic_interpolant.h"
#include "refine/keypoint_refiner.h"
#include "refine/observation_window.h"
#include "refine_scene.h"
#include "util/error.h"

namespace sceneglue {
namespace {

TEST(ObservationWindow, BlurredWindowEqualsTheWholeBlurredImageInsideItsRadius) {
  cv::Mat image(150, 200, CV_8UC1);
  cv::randu(image, 0, 256);
  constexpr double kSigma = 1.5, kRadius = 15.0;
  cv::Mat whole;
  image.convertTo(whole, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(whole, whole, cv::Size(0, 0), kSigma);
  const ceres::Grid2D<float, 1> grid(whole.ptr<float>(), 0, whole.rows, 0, whole.cols);
  const ceres::BiCubicInterpolator<ceres::Grid2D<float, 1>> expected(grid);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset(-kRadius / std::sqrt(2.0), kRadius / std::sqrt(2.0));
  // An interior window and one clipped by the image's corner.
  for (const cv::Point2d centre : {cv::Point2d(97.3, 71.6), cv::Point2d(6.2, 4.9)}) {
    const ObservationWindow w = CutObservationWindow(image, centre.x, centre.y, kRadius, kSigma);
    EXPECT_LT(w.Bytes(), image.total());
    const BlurredWindow blurred(w, kSigma);
    for (int k = 0; k < 200; ++k) {
      const double x = std::clamp(centre.x + offset(rng), 0.0, 199.0),
                   y = std::clamp(centre.y + offset(rng), 0.0, 149.0);
      double a, a_dr, a_dc, b, b_dr, b_dc;
      blurred.Interpolator().Evaluate(y, x, &a, &a_dr, &a_dc);
      expected.Evaluate(y, x, &b, &b_dr, &b_dc);
      EXPECT_NEAR(a, b, 1e-6) << "at (" << x << ", " << y << ")";
      EXPECT_NEAR(a_dc, b_dc, 1e-6);
      EXPECT_NEAR(a_dr, b_dr, 1e-6);
    }
  }
  EXPECT_THROW(CutObservationWindow(cv::Mat(10, 10, CV_32F), 5, 5, 3, 1), Error);
}

TEST(BicubicInterpolant, IsCeresBiCubicInterpolatorBitForBit) {
  // A window addressed from (row0, col0) = (100, 200), points inside it, on its edges and beyond (clamped).
  constexpr int kRows = 23, kCols = 17, kRow0 = 100, kCol0 = 200;
  cv::Mat values(kRows, kCols, CV_32F);
  cv::randu(values, 0.0, 1.0);
  const ceres::Grid2D<float, 1> grid(values.ptr<float>(), kRow0, kRow0 + kRows, kCol0, kCol0 + kCols);
  const ceres::BiCubicInterpolator<ceres::Grid2D<float, 1>> expected(grid);
  const BicubicInterpolant interpolant(values.ptr<float>(), kRow0, kCol0, kRows, kCols);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> row(kRow0 - 3, kRow0 + kRows + 3), col(kCol0 - 3, kCol0 + kCols + 3);
  constexpr int kPoints = 5000;
  std::vector<double> rs(kPoints), cs(kPoints), f(kPoints), dfdr(kPoints), dfdc(kPoints);
  for (int k = 0; k < kPoints; ++k) rs[k] = row(rng), cs[k] = col(rng);
  rs[0] = kRow0, cs[0] = kCol0;  // grid points and the last row / column exactly
  rs[1] = kRow0 + kRows - 1, cs[1] = kCol0 + kCols - 1;
  interpolant.EvaluateMany(rs.data(), cs.data(), kPoints, f.data(), dfdr.data(), dfdc.data());
  for (int k = 0; k < kPoints; ++k) {
    double e, e_dr, e_dc, g, g_dr, g_dc;
    expected.Evaluate(rs[k], cs[k], &e, &e_dr, &e_dc);
    interpolant.Evaluate(rs[k], cs[k], &g, &g_dr, &g_dc);
    ASSERT_EQ(f[k], e) << "at (" << rs[k] << ", " << cs[k] << ")";
    ASSERT_EQ(dfdr[k], e_dr);
    ASSERT_EQ(dfdc[k], e_dc);
    ASSERT_EQ(g, e);
    ASSERT_EQ(g_dr, e_dr);
    ASSERT_EQ(g_dc, e_dc);
  }
}

TEST(KeypointRefiner, LoadsEachImageOnceInOrderAndGivesTheInMemoryResult) {
  const testing::RefineScene s = testing::MakeRefineScene(3);
  std::vector<ImageFeatures> in_memory = s.perturbed, streamed = s.perturbed;
  KeypointRefinementOptions options;
  const KeypointRefinementStats a = RefineKeypoints(s.images, in_memory, s.tracks, options);
  std::vector<size_t> loaded;
  const KeypointRefinementStats b = RefineKeypoints(
      s.images.size(),
      [&](size_t image) {
        loaded.push_back(image);
        return s.images[image].clone();  // the caller's copy goes when the loader's result does
      },
      streamed, s.tracks, options);
  EXPECT_EQ(loaded, (std::vector<size_t>{0, 1, 2}));
  for (size_t v = 0; v < s.images.size(); ++v) EXPECT_EQ(streamed[v].keypoints, in_memory[v].keypoints);
  EXPECT_EQ(a.num_moved, b.num_moved);
  EXPECT_GT(b.num_moved, 0u);
  EXPECT_GT(b.peak_window_mb, 0.0);
  // An image of the wrong size is named.
  std::vector<ImageFeatures> wrong = s.perturbed;
  EXPECT_THROW(
      RefineKeypoints(
          s.images.size(), [&](size_t) { return cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)); }, wrong, s.tracks, options),
      Error);
}

TEST(BenchRefine, WindowMemoryDoesNotGrowWithTheSequenceAndKeypointsReturnToTheTruth) {
  BenchRefineOptions o;
  o.points_per_image = 8;
  o.images = 12;
  const BenchRefineSummary short_run = RunBenchRefine(o);
  o.images = 36;
  const BenchRefineSummary long_run = RunBenchRefine(o);
  EXPECT_EQ(long_run.num_tracks, 32u * 8u);
  EXPECT_EQ(long_run.num_observations, long_run.num_tracks * o.track_length);
  // Windows are held only for the tracks that span the current image.
  EXPECT_GT(short_run.refinement.peak_window_mb, 0.0);
  EXPECT_NEAR(long_run.refinement.peak_window_mb, short_run.refinement.peak_window_mb,
              0.05 * short_run.refinement.peak_window_mb);
  EXPECT_GT(long_run.median_error_before_px, 0.5);
  EXPECT_LT(long_run.median_error_after_px, 0.05);
  o.track_length = 1;
  EXPECT_THROW(RunBenchRefine(o), Error);
}

}  // namespace
}  // namespace sceneglue
