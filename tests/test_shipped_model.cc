// The shipped SIFT model: it loads through the default look-up, matches
// rendered homography pairs precisely, and keeps up with the nn baseline there.
#include <gtest/gtest.h>

#include <random>

#include "eval/homography_ground_truth.h"
#include "features/sift_extractor.h"
#include "matcher/default_weights.h"
#include "matcher/nn_matcher.h"
#include "matcher/sceneglue_matcher.h"
#include "synthetic/random_homography.h"
#include "synthetic/textured_scene.h"

namespace sceneglue {
namespace {

TEST(ShippedModel, MatchesRenderedPairsAboutAsWellAsNearestNeighbour) {
  const std::string weights = ResolveWeights("", kDefaultSiftWeights);
  ASSERT_FALSE(weights.empty()) << "models/" << kDefaultSiftWeights << " is part of the repository";
  SceneGlueMatcherOptions options;
  options.weights_path = weights;
  const SceneGlueMatcher matcher(options);
  EXPECT_EQ(matcher.DescriptorDim(), 128);
  SiftOptions sift_options;
  sift_options.max_keypoints = 1024;
  const SiftExtractor sift(sift_options);
  NearestNeighborOptions nn;
  nn.ratio_threshold = 0.8;
  size_t sg_correct = 0, sg_matches = 0, nn_correct = 0;
  for (uint64_t seed : {7, 8, 9}) {
    const cv::Mat image0 = RenderTexturedScene(TexturedSceneOptions{}, seed);
    std::mt19937_64 rng(seed);
    const cv::Matx33d h = SampleHomography(HomographySamplerOptions{}, 640, 480, rng);
    const ImageFeatures f0 = sift.Extract(image0), f1 = sift.Extract(WarpImage(image0, h, 640, 480));
    const HomographyGroundTruth gt = ComputeHomographyGroundTruth(f0, f1, h, HomographyGroundTruthOptions{});
    const auto sg = EvaluateMatches(f0, f1, matcher.Match(f0, f1), h, gt, HomographyGroundTruthOptions{});
    const auto base = EvaluateMatches(f0, f1, MatchNearestNeighbor(f0, f1, nn), h, gt, HomographyGroundTruthOptions{});
    sg_correct += sg.num_correct;
    sg_matches += sg.num_matches;
    nn_correct += base.num_correct;
  }
  std::cout << "[shipped] sceneglue " << sg_correct << "/" << sg_matches << " correct, nn+ratio " << nn_correct
            << " correct\n";
  // Measured when version 2 was shipped: 828 of 864 correct (95.8%) against
  // nn's 784 on these three pairs (version 1: 810 of 841); the bounds leave slack for bf16 / fp32 and
  // platform rounding while still failing a broken or untrained model.
  EXPECT_GE(static_cast<double>(sg_correct) / sg_matches, 0.90);
  EXPECT_GE(sg_correct, static_cast<size_t>(0.85 * nn_correct));
}

}  // namespace
}  // namespace sceneglue
