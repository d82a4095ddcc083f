#include "eval/relative_pose_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "eval/pose_auc.h"
#include "geometry/rigid3d.h"
#include "scene/pixel_convention.h"
#include "util/error.h"
#include "util/statistics.h"

namespace sceneglue {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
// recoverPose's distance threshold for cheirality: far points count (as SuperGlue's 1e9).
constexpr double kCheiralityDistance = 1e9;
// A GT translation shorter than this is a pure rotation (no direction to compare).
constexpr double kMinTranslationNorm = 1e-12;

Eigen::Vector2d Normalize(const Eigen::Vector2d& pixel, const Eigen::Matrix3d& k) {
  const Eigen::Vector2d colmap = ToColmapPixel(pixel);  // K is in COLMAP's convention
  return {(colmap.x() - k(0, 2)) / k(0, 0), (colmap.y() - k(1, 2)) / k(1, 1)};
}

}  // namespace

void RelativePoseEvalOptions::Check() const {
  SG_CHECK(ransac_px > 0, "relative pose: RANSAC threshold must be > 0 px, got ", ransac_px);
  SG_CHECK(ransac_confidence > 0 && ransac_confidence < 1, "relative pose: RANSAC confidence must be in (0, 1), got ",
           ransac_confidence);
  SG_CHECK(epipolar_threshold > 0, "relative pose: epipolar threshold must be > 0, got ", epipolar_threshold);
  SG_CHECK(!auc_thresholds_deg.empty(), "relative pose: no AUC thresholds");
  for (double t : auc_thresholds_deg)
    SG_CHECK(t > 0 && t <= 180, "relative pose: AUC threshold ", t, " deg not in (0, 180]");
  SG_CHECK(!seeds.empty(), "relative pose: at least one RANSAC seed is needed");
  SG_CHECK(min_matches >= 5, "relative pose: the essential matrix needs >= 5 matches, min_matches is ", min_matches);
}

PairCorrespondences CorrespondencesFromMatches(const ImageFeatures& features0, const ImageFeatures& features1,
                                               const PairMatches& matches) {
  SG_CHECK(matches.matches0.size() == features0.Size(), "matches0 has ", matches.matches0.size(),
           " entries for an image with ", features0.Size(), " keypoints");
  PairCorrespondences c;
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    const int32_t j = matches.matches0[i];
    if (j < 0) continue;
    SG_CHECK(static_cast<size_t>(j) < features1.Size(), "matches0[", i, "] = ", j,
             " is out of range for an image with ", features1.Size(), " keypoints");
    c.points0.emplace_back(features0.keypoints[2 * i], features0.keypoints[2 * i + 1]);
    c.points1.emplace_back(features1.keypoints[2 * j], features1.keypoints[2 * j + 1]);
  }
  return c;
}

RelativePoseEstimate EstimateRelativePose(const PairCorrespondences& correspondences, const Eigen::Matrix3d& K0,
                                          const Eigen::Matrix3d& K1, const RelativePoseEvalOptions& options,
                                          uint64_t seed) {
  RelativePoseEstimate best;
  const size_t n = correspondences.points0.size();
  if (n < static_cast<size_t>(options.min_matches)) return best;
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<cv::Point2d> p0, p1;
  p0.reserve(n);
  p1.reserve(n);
  for (size_t i : order) {
    const Eigen::Vector2d a = Normalize(correspondences.points0[i], K0);
    const Eigen::Vector2d b = Normalize(correspondences.points1[i], K1);
    p0.emplace_back(a.x(), a.y());
    p1.emplace_back(b.x(), b.y());
  }
  const double mean_focal = (K0(0, 0) + K0(1, 1) + K1(0, 0) + K1(1, 1)) / 4.0;
  cv::Mat mask;
  const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat e = cv::findEssentialMat(p0, p1, identity, cv::RANSAC, options.ransac_confidence,
                                         options.ransac_px / mean_focal, 1000, mask);
  if (e.empty()) return best;
  // findEssentialMat may return several stacked 3x3 candidates: keep the one
  // with the most points in front of both cameras.
  for (int row = 0; row + 3 <= e.rows; row += 3) {
    cv::Mat r, t, candidate_mask = mask.clone();
    const int inliers =
        cv::recoverPose(e.rowRange(row, row + 3), p0, p1, identity, r, t, kCheiralityDistance, candidate_mask);
    if (inliers > static_cast<int>(best.inliers) || !best.success) {
      best.success = true;
      best.inliers = static_cast<size_t>(inliers);
      cv::cv2eigen(r, best.rotation);
      Eigen::Vector3d tv;
      cv::cv2eigen(t, tv);
      best.translation = tv.normalized();
    }
  }
  return best;
}

double RotationErrorDeg(const Eigen::Matrix3d& estimate, const Eigen::Matrix3d& truth) {
  const Eigen::AngleAxisd difference(estimate.transpose() * truth);
  return std::abs(difference.angle()) * kRadToDeg;
}

double TranslationDirectionErrorDeg(const Eigen::Vector3d& estimate, const Eigen::Vector3d& truth) {
  if (truth.norm() < kMinTranslationNorm) return 0.0;
  const double angle = std::atan2(estimate.cross(truth).norm(), estimate.dot(truth)) * kRadToDeg;  // in [0, 180]
  return std::min(angle, 180.0 - angle);
}

std::vector<double> EpipolarErrors(const PairCorrespondences& correspondences, const RelativePosePair& gt) {
  const Eigen::Matrix3d e = CrossProductMatrix(gt.T_0to1.topRightCorner<3, 1>()) * gt.T_0to1.topLeftCorner<3, 3>();
  std::vector<double> errors;
  errors.reserve(correspondences.points0.size());
  for (size_t i = 0; i < correspondences.points0.size(); ++i) {
    const Eigen::Vector3d x0 = Normalize(correspondences.points0[i], gt.K0).homogeneous();
    const Eigen::Vector3d x1 = Normalize(correspondences.points1[i], gt.K1).homogeneous();
    const Eigen::Vector3d ex0 = e * x0;
    const Eigen::Vector3d etx1 = e.transpose() * x1;
    const double d = x1.dot(ex0);
    const double denominator0 = ex0.head<2>().squaredNorm();
    const double denominator1 = etx1.head<2>().squaredNorm();
    errors.push_back(denominator0 > 0 && denominator1 > 0 ? d * d * (1.0 / denominator0 + 1.0 / denominator1)
                                                          : std::numeric_limits<double>::infinity());
  }
  return errors;
}

std::vector<double> EpipolarDistancesPx(const PairCorrespondences& correspondences, const RelativePosePair& gt) {
  const Eigen::Matrix3d e = CrossProductMatrix(gt.T_0to1.topRightCorner<3, 1>()) * gt.T_0to1.topLeftCorner<3, 3>();
  // Normalised distances scale to pixels by the focal length of the image the line lies in.
  const double focal0 = (gt.K0(0, 0) + gt.K0(1, 1)) / 2, focal1 = (gt.K1(0, 0) + gt.K1(1, 1)) / 2;
  std::vector<double> distances;
  distances.reserve(correspondences.points0.size());
  for (size_t i = 0; i < correspondences.points0.size(); ++i) {
    const Eigen::Vector3d x0 = Normalize(correspondences.points0[i], gt.K0).homogeneous();
    const Eigen::Vector3d x1 = Normalize(correspondences.points1[i], gt.K1).homogeneous();
    const Eigen::Vector3d line1 = e * x0, line0 = e.transpose() * x1;
    const double d = std::abs(x1.dot(line1));
    const double n0 = line0.head<2>().norm(), n1 = line1.head<2>().norm();
    distances.push_back(n0 > 0 && n1 > 0 ? 0.5 * (d / n1 * focal1 + d / n0 * focal0)
                                         : std::numeric_limits<double>::infinity());
  }
  return distances;
}

PairPoseResult EvaluatePairPose(const RelativePosePair& gt, size_t num_keypoints0,
                                const PairCorrespondences& correspondences, const RelativePoseEvalOptions& options) {
  PairPoseResult r;
  r.name0 = gt.name0;
  r.name1 = gt.name1;
  r.num_keypoints0 = num_keypoints0;
  r.num_matches = correspondences.points0.size();
  const std::vector<double> errors = EpipolarErrors(correspondences, gt);
  const std::vector<double> distances_px = EpipolarDistancesPx(correspondences, gt);
  std::vector<double> correct_px;
  for (size_t i = 0; i < errors.size(); ++i) {
    if (errors[i] < options.epipolar_threshold) correct_px.push_back(distances_px[i]);
  }
  r.num_correct = correct_px.size();
  r.median_epipolar_px = Median(std::move(correct_px));
  r.precision = r.num_matches > 0 ? static_cast<double>(r.num_correct) / r.num_matches : 0.0;
  r.matching_score = num_keypoints0 > 0 ? static_cast<double>(r.num_correct) / num_keypoints0 : 0.0;
  const Eigen::Matrix3d r_gt = gt.T_0to1.topLeftCorner<3, 3>();
  const Eigen::Vector3d t_gt = gt.T_0to1.topRightCorner<3, 1>();
  for (uint64_t seed : options.seeds) {
    const RelativePoseEstimate estimate = EstimateRelativePose(correspondences, gt.K0, gt.K1, options, seed);
    const double inf = std::numeric_limits<double>::infinity();
    const double rotation = estimate.success ? RotationErrorDeg(estimate.rotation, r_gt) : inf;
    const double translation = estimate.success ? TranslationDirectionErrorDeg(estimate.translation, t_gt) : inf;
    r.rotation_errors_deg.push_back(rotation);
    r.translation_errors_deg.push_back(translation);
    r.errors_deg.push_back(std::max(rotation, translation));
    r.inliers.push_back(estimate.inliers);
  }
  return r;
}

RelativePoseReport SummarizeRelativePose(std::vector<PairPoseResult> pairs, const RelativePoseEvalOptions& options) {
  RelativePoseReport report;
  report.pairs = std::move(pairs);
  const size_t num_seeds = options.seeds.size();
  report.auc_mean.assign(options.auc_thresholds_deg.size(), 0.0);
  for (size_t s = 0; s < num_seeds; ++s) {
    std::vector<double> errors;
    for (const PairPoseResult& p : report.pairs) {
      SG_CHECK(p.errors_deg.size() == num_seeds, "pair ", p.name0, " ", p.name1, " has ", p.errors_deg.size(),
               " pose errors for ", num_seeds, " seeds");
      errors.push_back(p.errors_deg[s]);
    }
    std::vector<double> aucs;
    for (size_t t = 0; t < options.auc_thresholds_deg.size(); ++t) {
      aucs.push_back(errors.empty() ? 0.0 : ErrorAuc(errors, options.auc_thresholds_deg[t]));
      report.auc_mean[t] += aucs.back() / num_seeds;
    }
    report.auc_per_seed.push_back(aucs);
  }
  report.auc_standard_error.assign(options.auc_thresholds_deg.size(), 0.0);
  for (size_t t = 0; t < options.auc_thresholds_deg.size() && num_seeds > 1; ++t) {
    double squares = 0;
    for (const std::vector<double>& aucs : report.auc_per_seed) squares += std::pow(aucs[t] - report.auc_mean[t], 2);
    report.auc_standard_error[t] = std::sqrt(squares / (num_seeds - 1) / num_seeds);
  }
  std::vector<double> pair_medians;
  for (const PairPoseResult& p : report.pairs) {
    if (p.num_correct > 0) pair_medians.push_back(p.median_epipolar_px);
  }
  report.median_epipolar_px = Median(std::move(pair_medians));
  for (const PairPoseResult& p : report.pairs) {
    report.mean_precision += p.precision;
    report.mean_matching_score += p.matching_score;
    report.mean_matches += p.num_matches;
  }
  if (!report.pairs.empty()) {
    report.mean_precision /= report.pairs.size();
    report.mean_matching_score /= report.pairs.size();
    report.mean_matches /= report.pairs.size();
  }
  return report;
}

}  // namespace sceneglue
