// Nearest-neighbour matching and homography ground truth on constructed and
// rendered inputs.
#include <gtest/gtest.h>

#include <random>

#include "eval/homography_ground_truth.h"
#include "features/sift_extractor.h"
#include "matcher/nn_matcher.h"
#include "synthetic/random_homography.h"
#include "synthetic/textured_scene.h"
#include "util/error.h"

namespace sceneglue {
namespace {

ImageFeatures RandomFeatures(size_t n, int dim, std::mt19937_64& rng) {
  std::normal_distribution<float> normal;
  ImageFeatures f;
  f.descriptor_dim = dim;
  f.width = 640;
  f.height = 480;
  f.descriptors.resize(n * dim);
  for (size_t i = 0; i < n; ++i) {
    float norm = 0;
    for (int d = 0; d < dim; ++d) norm += std::pow(f.descriptors[i * dim + d] = normal(rng), 2.f);
    for (int d = 0; d < dim; ++d) f.descriptors[i * dim + d] /= std::sqrt(norm);
    f.keypoints.push_back(static_cast<float>(i % 600));
    f.keypoints.push_back(static_cast<float>(i % 400));
    f.scores.push_back(1.f);
  }
  return f;
}

TEST(NearestNeighbor, RecoversAPermutationAndAppliesRatioAndDistance) {
  std::mt19937_64 rng(1);
  const ImageFeatures f0 = RandomFeatures(50, 32, rng);
  ImageFeatures f1 = f0;
  std::vector<int> permutation(50);
  std::iota(permutation.begin(), permutation.end(), 0);
  std::shuffle(permutation.begin(), permutation.end(), rng);
  for (int i = 0; i < 50; ++i)
    std::copy_n(f0.descriptors.begin() + i * 32, 32, f1.descriptors.begin() + permutation[i] * 32);
  const PairMatches m = MatchNearestNeighbor(f0, f1, NearestNeighborOptions{});
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(m.matches0[i], permutation[i]);
    EXPECT_NEAR(m.scores0[i], 1.f, 1e-5);
  }
  NearestNeighborOptions flann;
  flann.use_flann = true;
  flann.flann_checks = 256;
  const PairMatches approx = MatchNearestNeighbor(f0, f1, flann);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(approx.matches0[i], permutation[i]);
    EXPECT_NEAR(approx.scores0[i], 1.f, 1e-4);
  }
  // Two slightly different copies of descriptor 0 in image 1: the nearest and
  // second nearest are almost equally far, so the ratio test drops the match.
  std::normal_distribution<float> noise(0.f, 0.02f);
  for (int slot : {permutation[0], permutation[1]}) {
    float norm = 0.f;
    for (int d = 0; d < 32; ++d) norm += std::pow(f1.descriptors[slot * 32 + d] = f0.descriptors[d] + noise(rng), 2.f);
    for (int d = 0; d < 32; ++d) f1.descriptors[slot * 32 + d] /= std::sqrt(norm);
  }
  EXPECT_GE(MatchNearestNeighbor(f0, f1, NearestNeighborOptions{}).matches0[0], 0);
  NearestNeighborOptions ratio;
  ratio.ratio_threshold = 0.8;
  EXPECT_EQ(MatchNearestNeighbor(f0, f1, ratio).matches0[0], -1);
  // A distance threshold below every true distance drops everything of a random set.
  const ImageFeatures other = RandomFeatures(50, 32, rng);
  NearestNeighborOptions distance;
  distance.distance_threshold = 0.5;
  EXPECT_EQ(MatchNearestNeighbor(f0, other, distance).NumMatches(), 0u);
  NearestNeighborOptions bad;
  bad.ratio_threshold = 1.5;
  EXPECT_THROW(MatchNearestNeighbor(f0, f1, bad), Error);
}

TEST(HomographyGroundTruth, LabelsMatchesDustbinsAndIgnoredExactly) {
  const cv::Matx33d h(1.1, 0.05, 12.0, -0.03, 0.95, 7.0, 1e-5, 2e-5, 1.0);
  ImageFeatures f0, f1;
  for (ImageFeatures* f : {&f0, &f1}) {
    f->width = 640;
    f->height = 480;
    f->descriptor_dim = 1;
  }
  auto add = [](ImageFeatures* f, cv::Point2d p) {
    f->keypoints.push_back(static_cast<float>(p.x));
    f->keypoints.push_back(static_cast<float>(p.y));
    f->scores.push_back(1.f);
    f->descriptors.push_back(0.f);
  };
  // 0: exact partner; 1: partner 2 px off (match); 2: partner 4 px off (ignored);
  // 3: projects outside image 1 (dustbin); 4: nothing nearby (dustbin).
  const std::vector<cv::Point2d> p0 = {{100, 100}, {300, 200}, {400, 300}, {630, 470}, {50, 400}};
  for (const auto& p : p0) add(&f0, p);
  add(&f1, ApplyHomography(h, p0[0]));
  add(&f1, ApplyHomography(h, p0[1]) + cv::Point2d(2.0, 0.0));
  add(&f1, ApplyHomography(h, p0[2]) + cv::Point2d(0.0, 4.0));
  add(&f1, {600, 20});  // partnerless in image 1
  const HomographyGroundTruth gt = ComputeHomographyGroundTruth(f0, f1, h, HomographyGroundTruthOptions{});
  EXPECT_EQ(gt.matches0, (std::vector<int32_t>{0, 1, kGtIgnored, kGtUnmatched, kGtUnmatched}));
  EXPECT_EQ(gt.matches1, (std::vector<int32_t>{0, 1, kGtIgnored, kGtUnmatched}));
  EXPECT_EQ(gt.NumMatches(), 2u);

  PairMatches predicted;
  predicted.matches0 = {0, 3, 2, -1, -1};  // one right, one wrong, one within 4 px (not correct at 3 px)
  predicted.scores0.assign(5, 1.f);
  const MatchPrecisionRecall pr = EvaluateMatches(f0, f1, predicted, h, gt, HomographyGroundTruthOptions{});
  EXPECT_EQ(pr.num_matches, 3u);
  EXPECT_EQ(pr.num_correct, 1u);
  EXPECT_EQ(pr.num_gt_recovered, 1u);
  EXPECT_DOUBLE_EQ(pr.Recall(), 0.5);
}

TEST(SiftNearestNeighbor, MatchesARenderedPairWithHighPrecision) {
  const cv::Mat image0 = RenderTexturedScene(TexturedSceneOptions{}, 21);
  std::mt19937_64 rng(21);
  const cv::Matx33d h = SampleHomography(HomographySamplerOptions{}, 640, 480, rng);
  const cv::Mat image1 = WarpImage(image0, h, 640, 480);
  SiftOptions options;
  options.max_keypoints = 1024;
  const SiftExtractor sift(options);
  const ImageFeatures f0 = sift.Extract(image0), f1 = sift.Extract(image1);
  const HomographyGroundTruth gt = ComputeHomographyGroundTruth(f0, f1, h, HomographyGroundTruthOptions{});
  EXPECT_GT(gt.NumMatches(), 100u);
  NearestNeighborOptions nn;
  nn.ratio_threshold = 0.8;
  const PairMatches m = MatchNearestNeighbor(f0, f1, nn);
  const MatchPrecisionRecall pr = EvaluateMatches(f0, f1, m, h, gt, HomographyGroundTruthOptions{});
  EXPECT_GT(pr.num_correct, 80u);
  EXPECT_GT(pr.Precision(), 0.85);

  // FLANN is approximate but must agree with brute force on nearly every match.
  nn.use_flann = true;
  const PairMatches approx = MatchNearestNeighbor(f0, f1, nn);
  size_t same = 0;
  for (size_t i = 0; i < m.matches0.size(); ++i) same += m.matches0[i] >= 0 && approx.matches0[i] == m.matches0[i];
  EXPECT_GE(same, static_cast<size_t>(0.95 * m.NumMatches()));
  EXPECT_LE(approx.NumMatches(), m.NumMatches() + m.NumMatches() / 20);
}

}  // namespace
}  // namespace sceneglue
