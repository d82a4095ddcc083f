// Relative-pose evaluation of matches (the SuperGlue / LoFTR protocol):
// essential matrix by RANSAC on calibrated matches (threshold in pixels over
// the mean focal length), the best of its candidates by cheirality inliers,
// error = max(rotation error, translation-direction error) in degrees, and
// exact AUC at 5 / 10 / 20 degrees; precision = share of matches with
// symmetric epipolar distance (normalised coordinates) below 5e-4; matching
// score = correct matches / keypoints of image 0.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "eval/relpose_pairs.h"
#include "features/image_features.h"

namespace sceneglue {

struct RelativePoseEvalOptions {
  double ransac_px = 1.0;  // RANSAC threshold in pixels (divided by the mean focal length)
  double ransac_confidence = 0.99999;
  double epipolar_threshold = 5e-4;  // a match is correct below this (normalised coordinates)
  std::vector<double> auc_thresholds_deg = {5.0, 10.0, 20.0};
  std::vector<uint64_t> seeds = {0, 1, 2};  // RANSAC runs per pair; the report is their mean
  int min_matches = 5;                      // fewer matches: the pose is a failure (infinite error)

  void Check() const;
};

struct PairPoseResult {
  std::string name0, name1;
  size_t num_keypoints0 = 0;
  size_t num_matches = 0;
  size_t num_correct = 0;     // epipolar distance below the threshold
  double precision = 0;       // num_correct / num_matches (0 without matches)
  double matching_score = 0;  // num_correct / num_keypoints0
  // Median over the correct matches of the distance to the GT epipolar line in
  // pixels (mean of both images): how exact the keypoints are, without RANSAC's noise.
  double median_epipolar_px = 0;
  std::vector<double> errors_deg;  // per seed: max(R, t) error; infinity when estimation failed
  std::vector<double> rotation_errors_deg, translation_errors_deg;
  std::vector<size_t> inliers;  // per seed: RANSAC inliers of the chosen pose
};

struct RelativePoseReport {
  std::vector<PairPoseResult> pairs;
  std::vector<std::vector<double>> auc_per_seed;  // [seed][threshold], in [0, 1]
  std::vector<double> auc_mean;                   // [threshold]: mean over seeds
  // [threshold]: the seeds' standard deviation over sqrt(seeds) (0 with one
  // seed): on fountain-P11 one seed's AUC@5 spreads by ~1.1 points, so a
  // difference of a few tenths needs ~100 seeds to be told from noise.
  std::vector<double> auc_standard_error;
  double mean_precision = 0, mean_matching_score = 0, mean_matches = 0;
  double median_epipolar_px = 0;  // median over pairs of their median_epipolar_px (pairs with correct matches)
};

// Matched keypoints of one pair (project pixel convention: pixel centres at integers).
struct PairCorrespondences {
  std::vector<Eigen::Vector2d> points0, points1;
};
PairCorrespondences CorrespondencesFromMatches(const ImageFeatures& features0, const ImageFeatures& features1,
                                               const PairMatches& matches);

struct RelativePoseEstimate {
  bool success = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // cam1_from_cam0
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // unit direction
  size_t inliers = 0;
};
// `seed` permutes the correspondences before RANSAC (OpenCV's RANSAC has a
// fixed internal seed, so the order is what varies its samples).
RelativePoseEstimate EstimateRelativePose(const PairCorrespondences& correspondences, const Eigen::Matrix3d& K0,
                                          const Eigen::Matrix3d& K1, const RelativePoseEvalOptions& options,
                                          uint64_t seed);

// Angular errors in degrees of an estimate against T_0to1; the translation
// error ignores the sign of t (E defines it only up to sign) and is 0 for a
// GT translation of zero length.
double RotationErrorDeg(const Eigen::Matrix3d& estimate, const Eigen::Matrix3d& truth);
double TranslationDirectionErrorDeg(const Eigen::Vector3d& estimate, const Eigen::Vector3d& truth);

// Symmetric epipolar distance of each correspondence under the GT pose.
std::vector<double> EpipolarErrors(const PairCorrespondences& correspondences, const RelativePosePair& gt);
// Distance of each correspondence to its GT epipolar lines in pixels: the mean
// of the distance of point1 to the line of point0 and of point0 to the line of point1.
std::vector<double> EpipolarDistancesPx(const PairCorrespondences& correspondences, const RelativePosePair& gt);

PairPoseResult EvaluatePairPose(const RelativePosePair& gt, size_t num_keypoints0,
                                const PairCorrespondences& correspondences, const RelativePoseEvalOptions& options);

// Summaries over pairs (AUC per seed, the mean over seeds, mean precision / score).
RelativePoseReport SummarizeRelativePose(std::vector<PairPoseResult> pairs, const RelativePoseEvalOptions& options);

}  // namespace sceneglue
