// `sceneglue eval homography-dataset`: per pair of a GT-homography dataset,
// the number of matches, precision at a pixel threshold, and the mean corner
// error of the RANSAC homography estimated from the matches.
#include <iomanip>
#include <iostream>
#include <opencv2/calib3d.hpp>

#include "apps/commands.h"
#include "eval/homography_dataset.h"
#include "eval/homography_ground_truth.h"
#include "features/feature_file.h"
#include "matcher/match_file.h"
#include "pairs/pair_file.h"
#include "util/error.h"

namespace sceneglue {
namespace {

struct EvalDatasetOptions {
  std::string dataset, features, matches, write_pairs;
  double threshold_px = 3.0;
  double ransac_px = 3.0;
  double corner_px = 5.0;  // "pair solved" when the mean corner error is below this
};

void RunEvalDataset(const EvalDatasetOptions& o) {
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
    const auto m = ReadPairMatches(matches_file, p.name0, p.name1, f0.Size());
    SG_CHECK(m.has_value(), o.matches, ": pair ", p.name0, " ", p.name1, " has no matches");
    HomographyGroundTruthOptions gt_options;
    gt_options.match_threshold_px = o.threshold_px;
    gt_options.unmatched_threshold_px = std::max(o.threshold_px, gt_options.unmatched_threshold_px);
    const HomographyGroundTruth gt = ComputeHomographyGroundTruth(f0, f1, p.h, gt_options);
    const MatchPrecisionRecall pr = EvaluateMatches(f0, f1, *m, p.h, gt, gt_options);
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < m->matches0.size(); ++i) {
      if (m->matches0[i] < 0) continue;
      a.emplace_back(f0.keypoints[2 * i], f0.keypoints[2 * i + 1]);
      b.emplace_back(f1.keypoints[2 * m->matches0[i]], f1.keypoints[2 * m->matches0[i] + 1]);
    }
    double corner = std::numeric_limits<double>::infinity();
    if (a.size() >= 4) {
      const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, o.ransac_px, cv::noArray(), 2000, 0.999);
      if (!h.empty()) corner = MeanCornerError(cv::Matx33d(h), p.h, f0.width, f0.height);
    }
    solved += corner < o.corner_px;
    precision_sum += pr.Precision();
    matches_sum += pr.num_matches;
    std::cout << "| " << p.name0 << " " << p.name1 << " | " << f0.Size() << " / " << f1.Size() << " | "
              << pr.num_matches << " | " << pr.num_correct << " | " << std::fixed << std::setprecision(3)
              << pr.Precision() << " | " << std::setprecision(2) << corner << " |\n";
    std::cout.unsetf(std::ios::fixed);
  }
  std::cout << "\nmean: " << std::fixed << std::setprecision(1) << static_cast<double>(matches_sum) / pairs.size()
            << " matches, precision " << std::setprecision(3) << precision_sum / pairs.size() << "; " << solved << "/" << pairs.size()
            << " pairs with mean corner error < " << std::setprecision(1) << o.corner_px << " px\n";
  std::cout.unsetf(std::ios::fixed);
}

}  // namespace

void RegisterEvalCommand(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "Evaluate matches against ground truth");
  eval->require_subcommand(1);
  auto* cmd = eval->add_subcommand("homography-dataset",
                                   "Precision and homography error on a dataset with GT homographies (HPatches/Oxford/EVD layout)");
  auto o = std::make_shared<EvalDatasetOptions>();
  cmd->add_option("--dataset", o->dataset, "Dataset folder")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--features", o->features, "features.h5 of the dataset images")->check(CLI::ExistingFile);
  cmd->add_option("--matches", o->matches, "matches.h5 of the dataset pairs")->check(CLI::ExistingFile);
  cmd->add_option("--write-pairs", o->write_pairs, "Write the dataset's pair list here (for `sceneglue match`)");
  cmd->add_option("--threshold", o->threshold_px, "Correct-match threshold in pixels")->capture_default_str();
  cmd->add_option("--ransac", o->ransac_px, "RANSAC threshold for the homography estimate")->capture_default_str();
  cmd->callback([o] { RunEvalDataset(*o); });
}

}  // namespace sceneglue
