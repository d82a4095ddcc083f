// SIFT / RootSIFT extraction on real rendered images: descriptor properties,
// limits, the keypoint pixel convention, and image reading errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "features/sift_extractor.h"
#include "synthetic/textured_scene.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// A dark image with one bright Gaussian blob centred at (cx, cy) (pixel
// centres at integers).
cv::Mat BlobImage(int width, int height, double cx, double cy, double sigma) {
  cv::Mat image(height, width, CV_8U);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(20 + 220 * std::exp(-r2 / (2 * sigma * sigma)));
    }
  return image;
}

// Distance from (x, y) to the closest keypoint.
double ClosestKeypoint(const ImageFeatures& f, double x, double y) {
  double best = 1e9;
  for (size_t i = 0; i < f.Size(); ++i)
    best = std::min(best, std::hypot(f.keypoints[2 * i] - x, f.keypoints[2 * i + 1] - y));
  return best;
}

TEST(Sift, RootSiftDescriptorsOnATexturedScene) {
  const cv::Mat image = RenderTexturedScene(TexturedSceneOptions{}, 5);
  SiftOptions options;
  options.max_keypoints = 300;
  const ImageFeatures f = SiftExtractor(options).Extract(image);
  ASSERT_EQ(f.Size(), 300u);
  f.Check("features");
  EXPECT_EQ(f.descriptor_dim, 128);
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.height, 480);
  EXPECT_FLOAT_EQ(f.scores[0], 1.0f);  // strongest first, normalised by the max response
  for (size_t i = 0; i < f.Size(); ++i) {
    EXPECT_GT(f.scores[i], 0.f);
    EXPECT_LE(f.scores[i], 1.f);
    if (i > 0) {
      EXPECT_LE(f.scores[i], f.scores[i - 1]);
    }
    double norm = 0;
    for (int d = 0; d < 128; ++d) {
      const float v = f.descriptors[i * 128 + d];
      EXPECT_GE(v, 0.f);  // RootSIFT is non-negative
      norm += v * v;
    }
    EXPECT_NEAR(norm, 1.0, 1e-4);
  }
}

double Dot128(const float* a, const float* b) {
  double dot = 0;
  for (int i = 0; i < kSiftDescriptorDim; ++i) dot += a[i] * b[i];
  return dot;
}

// A descriptor at 2x a keypoint's size sees what the same keypoint sees at 1x
// in the image downscaled by 2: the multi-scale blocks describe larger
// neighbourhoods, not noise. Block 0 is the extracted descriptor itself.
TEST(Sift, MultiScaleDescriptorsDescribeTheLargerNeighbourhood) {
  const cv::Mat image = RenderTexturedScene(TexturedSceneOptions{}, 9);
  SiftOptions options;
  options.resize_max = 0;
  options.max_keypoints = 300;
  const SiftExtractor sift(options);
  const ImageFeatures big = sift.Extract(image);
  ASSERT_GT(big.Size(), 100u);
  const ImageFeatures big_ms = sift.DescribeAtScales(image, big, {1.0, 2.0, 4.0});
  ASSERT_EQ(big_ms.descriptor_dim, 3 * kSiftDescriptorDim);
  ASSERT_EQ(big_ms.Size(), big.Size());
  for (size_t i = 0; i < big.Size(); ++i) {
    ASSERT_TRUE(std::equal(big.descriptors.begin() + i * 128, big.descriptors.begin() + (i + 1) * 128,
                           big_ms.descriptors.begin() + i * 384));
  }
  cv::Mat half;
  cv::resize(image, half, cv::Size(image.cols / 2, image.rows / 2), 0, 0, cv::INTER_AREA);
  ImageFeatures small = big;  // the same keypoints in the half-size image (pixel centres at integers)
  for (size_t i = 0; i < small.Size(); ++i) {
    small.keypoints[2 * i] = (big.keypoints[2 * i] + 0.5f) / 2.f - 0.5f;
    small.keypoints[2 * i + 1] = (big.keypoints[2 * i + 1] + 0.5f) / 2.f - 0.5f;
    small.scales[i] = big.scales[i] / 2.f;
  }
  // small at 4x (= 2x of the big size) against big at 4x: the same content.
  const ImageFeatures small_ms = sift.DescribeAtScales(half, small, {1.0, 4.0});
  double same = 0, other = 0;
  const size_t n = big.Size();
  for (size_t i = 0; i < n; ++i) {
    same += Dot128(big_ms.descriptors.data() + i * 384 + 256, small_ms.descriptors.data() + i * 256 + 128);
    other += Dot128(big_ms.descriptors.data() + i * 384 + 256, small_ms.descriptors.data() + ((i + 7) % n) * 256 + 128);
  }
  same /= n;
  other /= n;
  EXPECT_GT(same, 0.85) << "mean cosine of corresponding descriptors";
  EXPECT_GT(same - other, 0.2) << "corresponding " << same << " vs unrelated " << other;
  // The 4x block differs from the 1x block: it describes a larger neighbourhood.
  double self = 0;
  for (size_t i = 0; i < n; ++i)
    self += Dot128(big_ms.descriptors.data() + i * 384, big_ms.descriptors.data() + i * 384 + 256);
  EXPECT_LT(self / n, 0.9);
  EXPECT_THROW(sift.DescribeAtScales(image, big, {}), Error);
}

TEST(Sift, KeypointsUseIntegerPixelCentresAlsoAfterResizing) {
  const double cx = 100.0, cy = 61.0;
  const cv::Mat blob = BlobImage(200, 140, cx, cy, 4.0);
  SiftOptions options;
  options.resize_max = 0;
  const ImageFeatures f = SiftExtractor(options).Extract(blob);
  ASSERT_GT(f.Size(), 0u);
  EXPECT_LT(ClosestKeypoint(f, cx, cy), 0.1);

  // The same scene at twice the resolution (centre maps to 2c + 0.5), then
  // downscaled by resize_max: keypoints come back in the big image's frame.
  const cv::Mat big = BlobImage(400, 280, 2 * cx + 0.5, 2 * cy + 0.5, 8.0);
  options.resize_max = 200;
  const ImageFeatures g = SiftExtractor(options).Extract(big);
  EXPECT_EQ(g.width, 400);
  EXPECT_EQ(g.height, 280);
  ASSERT_GT(g.Size(), 0u);
  EXPECT_LT(ClosestKeypoint(g, 2 * cx + 0.5, 2 * cy + 0.5), 0.2);
}

// Blobs at known sub-pixel positions: the keypoints found on them carry no
// offset (OpenCV's own lie +0.25 px in x and y: its doubled base image).
TEST(Sift, KeypointsSitOnTheBlobsTheyFound) {
  constexpr int kGrid = 4, kSpacing = 100;
  for (const double sigma : {2.0, 3.0, 5.0}) {
    cv::Mat image(kGrid * kSpacing, kGrid * kSpacing, CV_8U, cv::Scalar(20));
    std::vector<cv::Point2d> centres;
    for (int gy = 0; gy < kGrid; ++gy)
      for (int gx = 0; gx < kGrid; ++gx)
        centres.emplace_back(50 + gx * kSpacing + 0.13 * gx + 0.07 * gy, 50 + gy * kSpacing + 0.11 * gy + 0.05 * gx);
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) {
        double v = 20;
        for (const auto& c : centres)
          v += 220 * std::exp(-((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y)) / (2 * sigma * sigma));
        image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(v);
      }
    SiftOptions options;
    options.resize_max = 0;
    const ImageFeatures f = SiftExtractor(options).Extract(image);
    double mean_dx = 0, mean_dy = 0;
    for (const auto& c : centres) {
      size_t best = 0;
      double best_d = 1e9;
      for (size_t i = 0; i < f.Size(); ++i) {
        const double d = std::hypot(f.keypoints[2 * i] - c.x, f.keypoints[2 * i + 1] - c.y);
        if (d < best_d) best_d = d, best = i;
      }
      ASSERT_LT(best_d, 0.2) << "blob sigma " << sigma << " at (" << c.x << ", " << c.y << ")";
      mean_dx += (f.keypoints[2 * best] - c.x) / centres.size();
      mean_dy += (f.keypoints[2 * best + 1] - c.y) / centres.size();
    }
    EXPECT_LT(std::abs(mean_dx), 0.06) << "blob sigma " << sigma;
    EXPECT_LT(std::abs(mean_dy), 0.06) << "blob sigma " << sigma;
  }
}

// The detection threshold sfm lowers to COLMAP's (SfmOptions): on a low-contrast
// image 0.02 finds more keypoints than OpenCV's 0.04, and keeps every keypoint
// 0.04 finds (a lower threshold only admits weaker DoG peaks).
TEST(Sift, LowerContrastThresholdAddsWeakerKeypointsAndKeepsTheStrongOnes) {
  cv::Mat image = RenderTexturedScene(TexturedSceneOptions{}, 5);
  if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  image.convertTo(image, CV_8U, 0.25, 96);  // a quarter of the contrast
  SiftOptions strict;
  strict.max_keypoints = -1;
  SiftOptions loose = strict;
  loose.contrast_threshold = 0.02;
  const ImageFeatures a = SiftExtractor(strict).Extract(image);
  const ImageFeatures b = SiftExtractor(loose).Extract(image);
  ASSERT_GT(a.Size(), 20u);
  EXPECT_GT(b.Size(), a.Size() * 3 / 2);
  size_t kept = 0;
  for (size_t i = 0; i < a.Size(); ++i) {
    kept += ClosestKeypoint(b, a.keypoints[2 * i], a.keypoints[2 * i + 1]) < 1e-3;
  }
  EXPECT_EQ(kept, a.Size());
}

TEST(Sift, OptionsAreCheckedAndImagesReadWithClearErrors) {
  SiftOptions bad;
  bad.max_keypoints = 0;
  EXPECT_THROW(SiftExtractor{bad}, Error);
  SiftOptions no_threshold;
  no_threshold.contrast_threshold = 0;
  EXPECT_THROW(SiftExtractor{no_threshold}, Error);
  try {
    ReadGrayImage("/nonexistent/photo.jpg");
    FAIL() << "read a missing image";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/photo.jpg"), std::string::npos);
  }
  // 16-bit PNG is read and scaled into 8 bits.
  const auto dir = testing::ScratchDir("features_images");
  cv::Mat deep(32, 48, CV_16U, cv::Scalar(65535));
  ASSERT_TRUE(cv::imwrite((dir / "deep.png").string(), deep));
  const cv::Mat gray = ReadGrayImage((dir / "deep.png").string());
  EXPECT_EQ(gray.type(), CV_8UC1);
  EXPECT_EQ(gray.at<uint8_t>(0, 0), 255);
}

}  // namespace
}  // namespace sceneglue
