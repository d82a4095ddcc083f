// `sceneglue demo`: two views of a procedurally generated textured scene
// related by a known homography; extract SIFT, match, and count how many
// matches are correct against the known H.
#include "pipelines/demo_matching.h"
#include "pipelines/option_vocabulary.h"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include "eval/homography_ground_truth.h"
#include "features/sift_extractor.h"
#include "matcher/default_weights.h"
#include "matcher/nn_matcher.h"
#include "matcher/sceneglue_matcher.h"
#include "synthetic/random_homography.h"
#include "synthetic/textured_scene.h"
#include "util/error.h"

namespace sceneglue {
namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Report(const std::string& name, const MatchPrecisionRecall& r, double seconds) {
  std::cout << "  " << std::left << std::setw(28) << name << std::right << std::setw(6) << r.num_matches << " matches, "
            << std::setw(6) << r.num_correct << " correct (precision " << std::fixed << std::setprecision(1)
            << 100.0 * r.Precision() << "%, recall " << 100.0 * r.Recall() << "% of " << r.num_gt_matches << " GT), "
            << std::setprecision(3) << seconds << " s\n";
  std::cout.unsetf(std::ios::fixed);
}

void SaveMatchImage(const std::string& path, const cv::Mat& image0, const cv::Mat& image1, const ImageFeatures& f0,
                    const ImageFeatures& f1, const PairMatches& matches) {
  std::vector<cv::KeyPoint> k0, k1;
  for (size_t i = 0; i < f0.Size(); ++i) k0.emplace_back(f0.keypoints[2 * i], f0.keypoints[2 * i + 1], 1.f);
  for (size_t i = 0; i < f1.Size(); ++i) k1.emplace_back(f1.keypoints[2 * i], f1.keypoints[2 * i + 1], 1.f);
  std::vector<cv::DMatch> dm;
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    if (matches.matches0[i] >= 0) dm.emplace_back(static_cast<int>(i), matches.matches0[i], 0.f);
  }
  cv::Mat canvas;
  cv::drawMatches(image0, k0, image1, k1, dm, canvas, cv::Scalar(0, 255, 0), cv::Scalar::all(-1), {},
                  cv::DrawMatchesFlags::NOT_DRAW_SINGLE_POINTS);
  SG_CHECK(cv::imwrite(path, canvas), path, ": cannot write the match image");
}

}  // namespace

void DemoMatchingOptions::Check() const {
  SG_CHECK(max_keypoints >= 1, "demo-matching: --max-keypoints must be >= 1, got ", max_keypoints);
  ParsePrecisionChoice(precision);
  SG_CHECK(ratio >= 0 && ratio <= 1, "demo-matching: --ratio must be in [0, 1], got ", ratio);
}

void RunDemoMatching(const DemoMatchingOptions& options) {
  options.Check();
  std::cout << "[1/3] rendering two views of a textured scene (seed " << options.seed << ")\n";
  TexturedSceneOptions scene;
  const cv::Mat image0 = RenderTexturedScene(scene, options.seed);
  std::mt19937_64 rng(options.seed);
  const cv::Matx33d h = SampleHomography(HomographySamplerOptions{}, scene.width, scene.height, rng);
  const cv::Mat image1 = WarpImage(image0, h, scene.width, scene.height);

  std::cout << "[2/3] extracting RootSIFT (max " << options.max_keypoints << " keypoints)\n";
  SiftOptions sift_options;
  sift_options.max_keypoints = options.max_keypoints;
  const SiftExtractor sift(sift_options);
  auto start = std::chrono::steady_clock::now();
  const ImageFeatures f0 = sift.Extract(image0);
  const ImageFeatures f1 = sift.Extract(image1);
  std::cout << "  " << f0.Size() << " + " << f1.Size() << " keypoints in " << std::setprecision(3) << Seconds(start)
            << " s\n";

  const HomographyGroundTruthOptions gt_options;
  const HomographyGroundTruth gt = ComputeHomographyGroundTruth(f0, f1, h, gt_options);
  std::cout << "[3/3] matching; a match is correct within " << gt_options.match_threshold_px
            << " px of the known homography\n";

  NearestNeighborOptions mutual;
  start = std::chrono::steady_clock::now();
  const PairMatches nn = MatchNearestNeighbor(f0, f1, mutual);
  Report("nn (mutual)", EvaluateMatches(f0, f1, nn, h, gt, gt_options), Seconds(start));
  NearestNeighborOptions ratio = mutual;
  ratio.ratio_threshold = options.ratio;
  start = std::chrono::steady_clock::now();
  const PairMatches nn_ratio = MatchNearestNeighbor(f0, f1, ratio);
  Report("nn (mutual, ratio " + std::to_string(options.ratio).substr(0, 4) + ")",
         EvaluateMatches(f0, f1, nn_ratio, h, gt, gt_options), Seconds(start));

  PairMatches best = nn_ratio;
  const std::string weights = ResolveWeights(options.weights, kDefaultSiftWeights);
  if (weights.empty()) {
    std::cout << "  sceneglue: skipped, no SIFT weights found (looked for " << kDefaultSiftWeights
              << " in $SCENEGLUE_MODELS, the install dir and models/; pass --weights FILE)\n";
  } else {
    SceneGlueMatcherOptions matcher_options;
    matcher_options.weights_path = weights;
    matcher_options.precision = options.precision;
    const SceneGlueMatcher matcher(matcher_options);
    start = std::chrono::steady_clock::now();
    best = matcher.Match(f0, f1);
    Report("sceneglue (" + matcher.ResolvedPrecision() + ")", EvaluateMatches(f0, f1, best, h, gt, gt_options),
           Seconds(start));
  }

  if (!options.save_dir.empty()) {
    std::filesystem::create_directories(options.save_dir);
    const std::string dir = options.save_dir + "/";
    SG_CHECK(cv::imwrite(dir + "image0.png", image0), dir, "image0.png: cannot write");
    SG_CHECK(cv::imwrite(dir + "image1.png", image1), dir, "image1.png: cannot write");
    SaveMatchImage(dir + "matches.png", image0, image1, f0, f1, best);
    std::cout << "wrote " << dir << "{image0,image1,matches}.png\n";
  }
}

}  // namespace sceneglue
