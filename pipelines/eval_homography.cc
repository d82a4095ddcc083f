// `sceneglue eval homography-dataset`: per pair of a GT-homography dataset,
// the number of matches, precision at a pixel threshold, and the mean corner
// error of the RANSAC homography estimated from the matches.
#include "pipelines/eval_homography.h"
#include "pipelines/option_vocabulary.h"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <random>
#include "eval/homography_dataset.h"
#include "eval/homography_ground_truth.h"
#include "eval/pose_auc.h"
#include "features/feature_file.h"
#include "features/image_list.h"
#include "features/match_file.h"
#include "features/sift_extractor.h"
#include "matcher/default_weights.h"
#include "matcher/nn_matcher.h"
#include "matcher/sceneglue_matcher.h"
#include "pairs/pair_file.h"
#include "training/rendered_training_pairs.h"
#include "training/training_pairs.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"
#include "util/statistics.h"

namespace sceneglue {
namespace {

// Mean corner error of the RANSAC homography from the matches (inf when it fails).
double HomographyCornerError(const ImageFeatures& f0, const ImageFeatures& f1, const PairMatches& m,
                             const cv::Matx33d& truth, double ransac_px) {
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < m.matches0.size(); ++i) {
    if (m.matches0[i] < 0) continue;
    a.emplace_back(f0.keypoints[2 * i], f0.keypoints[2 * i + 1]);
    b.emplace_back(f1.keypoints[2 * m.matches0[i]], f1.keypoints[2 * m.matches0[i] + 1]);
  }
  if (a.size() < 4) return std::numeric_limits<double>::infinity();
  const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, ransac_px, cv::noArray(), 2000, 0.999);
  return h.empty() ? std::numeric_limits<double>::infinity()
                   : MeanCornerError(cv::Matx33d(h), truth, f0.width, f0.height);
}

}  // namespace

void EvalDatasetOptions::Check() const {
  SG_CHECK(!dataset.empty(), "eval homography-dataset: --dataset is required");
  SG_CHECK(threshold_px > 0 && ransac_px > 0 && corner_px > 0, "eval homography-dataset: thresholds must be > 0");
}

void RunEvalDataset(const EvalDatasetOptions& o) {
  o.Check();
  const std::vector<HomographyPair> pairs = LoadHomographyDataset(o.dataset);
  if (!o.write_pairs.empty()) {
    std::vector<ImagePair> list;
    for (const auto& p : pairs) list.emplace_back(p.name0, p.name1);
    WritePairsFile(o.write_pairs, list);
    std::cout << "wrote " << list.size() << " pairs to " << o.write_pairs << "\n";
    if (o.features.empty()) return;
  }
  SG_CHECK(!o.features.empty() && !o.matches.empty(), "eval homography-dataset: --features and --matches are required");
  const FeatureFileReader features(o.features);
  const H5File matches_file(o.matches, H5Mode::kReadOnly);
  std::cout << "| pair | keypoints | matches | correct @" << o.threshold_px << "px | precision | corner error (px) |\n"
            << "|---|---:|---:|---:|---:|---:|\n";
  double precision_sum = 0;
  size_t solved = 0, matches_sum = 0;
  for (const auto& p : pairs) {
    const ImageFeatures f0 = features.Read(p.name0), f1 = features.Read(p.name1);
    const auto m = ReadPairMatches(matches_file, p.name0, p.name1, f0.Size(), f1.Size());
    SG_CHECK(m.has_value(), o.matches, ": pair ", p.name0, " ", p.name1, " has no matches");
    HomographyGroundTruthOptions gt_options;
    gt_options.match_threshold_px = o.threshold_px;
    gt_options.unmatched_threshold_px = std::max(o.threshold_px, gt_options.unmatched_threshold_px);
    const HomographyGroundTruth gt = ComputeHomographyGroundTruth(f0, f1, p.h, gt_options);
    const MatchPrecisionRecall pr = EvaluateMatches(f0, f1, *m, p.h, gt, gt_options);
    const double corner = HomographyCornerError(f0, f1, *m, p.h, o.ransac_px);
    solved += corner < o.corner_px;
    precision_sum += pr.Precision();
    matches_sum += pr.num_matches;
    std::cout << "| " << p.name0 << " " << p.name1 << " | " << f0.Size() << " / " << f1.Size() << " | "
              << pr.num_matches << " | " << pr.num_correct << " | " << std::fixed << std::setprecision(3)
              << pr.Precision() << " | " << std::setprecision(2) << corner << " |\n";
    std::cout.unsetf(std::ios::fixed);
  }
  std::cout << "\nmean: " << std::fixed << std::setprecision(1) << static_cast<double>(matches_sum) / pairs.size()
            << " matches, precision " << std::setprecision(3) << precision_sum / pairs.size() << "; " << solved << "/"
            << pairs.size() << " pairs with mean corner error < " << std::setprecision(1) << o.corner_px << " px\n";
  std::cout.unsetf(std::ios::fixed);
}

void EvalHomographyOptions::Check() const {
  ParseMatcherKind(matcher);
  ParsePrecisionChoice(precision);
  SG_CHECK(num_pairs >= 1 && max_keypoints >= 1, "eval homography: --num-pairs and --max-keypoints must be >= 1");
  SG_CHECK(ratio >= 0 && ratio <= 1, "eval homography: --ratio must be in [0, 1], got ", ratio);
  SG_CHECK(threshold_px > 0 && auc_px > 0 && ransac_px > 0, "eval homography: thresholds must be > 0");
}

void RunEvalHomography(const EvalHomographyOptions& o) {
  o.Check();
  std::vector<std::string> images;
  if (!o.split.empty()) {
    // The trainer's split.txt: evaluate on its held-out "val" images.
    images = ReadImageSplit(o.split).validation;
  } else {
    SG_CHECK(!o.images.empty(), "eval homography: give --images or --split");
    for (const std::string& name : ListImages(o.images)) images.push_back(o.images + "/" + name);
  }
  SG_CHECK(!images.empty(), o.split.empty() ? o.images : o.split, ": no images");
  std::unique_ptr<SceneGlueMatcher> sceneglue;
  std::string weights_used;
  if (o.matcher == "sceneglue") {
    SceneGlueMatcherOptions options;
    options.weights_path = ResolveWeights(o.weights, kDefaultSiftWeights);
    weights_used = options.weights_path;
    SG_CHECK(!options.weights_path.empty(), "eval homography: no SceneGlue weights (use --weights)");
    options.precision = o.precision;
    options.match_threshold = o.match_threshold;
    options.prune_visibility = o.prune_visibility;
    options.prune_signal = o.prune_signal;
    sceneglue = std::make_unique<SceneGlueMatcher>(options);
  }
  NearestNeighborOptions nn;
  nn.ratio_threshold = o.ratio;
  TrainingPairOptions pair_options = TrainingPairPreset(o.sampler);
  pair_options.num_keypoints = o.max_keypoints;
  // Weights trained with --multi-scale take the 4-scale descriptors they saw.
  if (sceneglue &&
      sceneglue->DescriptorDim() == kSiftDescriptorDim * static_cast<int>(kMultiScaleDescriptorFactors.size())) {
    pair_options.descriptor_scales = kMultiScaleDescriptorFactors;
  }
  pair_options.ground_truth.match_threshold_px = o.threshold_px;
  std::mt19937_64 rng(o.seed);
  size_t predicted = 0, correct = 0, gt = 0, recovered = 0, keypoints = 0, pruned = 0;
  std::vector<double> corner_errors;
  ProgressReporter progress("eval", o.num_pairs, "pairs");
  for (int i = 0; i < o.num_pairs; ++i) {
    TrainingPair pair;
    if (o.rendered) {
      std::vector<cv::Mat> photos;
      for (int k = 0; k < kPhotosPerRenderedScene; ++k) {
        photos.push_back(PrepareTrainingImage(ReadGrayImage(images[rng() % images.size()]), pair_options.width,
                                              pair_options.height));
      }
      pair = GenerateRenderedTrainingPair(photos, pair_options, rng()).pair;
    } else {
      const std::string& path = images[rng() % images.size()];
      const cv::Mat image = PrepareTrainingImage(ReadGrayImage(path), pair_options.width, pair_options.height);
      pair = GenerateTrainingPair(image, pair_options, rng());
    }
    const PairMatches m = sceneglue ? sceneglue->Match(pair.features0, pair.features1)
                                    : MatchNearestNeighbor(pair.features0, pair.features1, nn);
    const MatchPrecisionRecall pr = o.rendered ? EvaluateMatchesAgainstLabels(m, pair.ground_truth)
                                               : EvaluateMatches(pair.features0, pair.features1, m, pair.h,
                                                                 pair.ground_truth, pair_options.ground_truth);
    keypoints += pair.features0.Size() + pair.features1.Size();
    pruned += m.num_pruned0 + m.num_pruned1;
    predicted += pr.num_matches;
    correct += pr.num_correct;
    gt += pr.num_gt_matches;
    recovered += pr.num_gt_recovered;
    if (!o.rendered)
      corner_errors.push_back(HomographyCornerError(pair.features0, pair.features1, m, pair.h, o.ransac_px));
    progress.Advance();
  }
  progress.Finish();
  const double precision = predicted ? static_cast<double>(correct) / predicted : 0.0;
  const double recall = gt ? static_cast<double>(recovered) / gt : 0.0;
  const double f1 = F1Score(precision, recall);
  const double auc = o.rendered ? -1.0 : ErrorAuc(corner_errors, o.auc_px);  // no homography: no corner error
  nlohmann::ordered_json report = {{"images", o.images},
                                   {"num_pairs", o.num_pairs},
                                   {"seed", o.seed},
                                   {"max_keypoints", o.max_keypoints},
                                   {"sampler", o.sampler},
                                   {"rendered", o.rendered},
                                   {"matcher", o.matcher},
                                   {"weights", weights_used},
                                   {"ratio", o.matcher == "nn" ? o.ratio : 0.0},
                                   {"match_threshold", o.match_threshold},
                                   {"precision", precision},
                                   {"recall", recall},
                                   {"f1", f1},
                                   {"auc_at_" + std::to_string(static_cast<int>(o.auc_px)) + "px", auc},
                                   {"matches_per_pair", static_cast<double>(predicted) / o.num_pairs},
                                   {"prune_visibility", o.prune_visibility},
                                   {"prune_signal", o.prune_signal},
                                   {"pruned_share", keypoints ? static_cast<double>(pruned) / keypoints : 0.0}};
  std::cout << std::fixed << std::setprecision(2) << o.matcher << ": precision " << 100 * precision << "%, recall "
            << 100 * recall << "%, F1 " << 100 * f1 << "%, ";
  if (!o.rendered)
    std::cout << "AUC@" << std::setprecision(0) << o.auc_px << "px " << std::setprecision(2) << 100 * auc << "%, ";
  std::cout << std::setprecision(1) << static_cast<double>(predicted) / o.num_pairs << " matches per pair ("
            << o.num_pairs << " pairs)\n";
  if (o.prune_visibility > 0) {
    std::cout << "visibility pruning at " << std::setprecision(3) << o.prune_visibility << " (" << o.prune_signal
              << "): " << std::setprecision(1) << 100.0 * pruned / std::max<size_t>(1, keypoints)
              << "% of the keypoints left after the first blocks\n";
  }
  std::cout.unsetf(std::ios::fixed);
  if (!o.out.empty()) {
    const std::string text = report.dump(2) + "\n";
    WriteTextFileAtomically(o.out, text);
  }
}

}  // namespace sceneglue
