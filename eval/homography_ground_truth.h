// Ground-truth correspondences between two keypoint sets related by a known
// homography, and the precision / recall of predicted matches against them.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "features/image_features.h"

namespace sceneglue {

struct HomographyGroundTruthOptions {
  double match_threshold_px = 3.0;      // mutual nearest reprojections within this are matches
  double unmatched_threshold_px = 5.0;  // no keypoint within this (or outside the image): dustbin

  void Check() const;
};

// Label per keypoint of image 0 (and symmetrically of image 1).
constexpr int32_t kGtUnmatched = -1;  // dustbin: truly has no partner
constexpr int32_t kGtIgnored = -2;    // ambiguous: a partner between the two thresholds

struct HomographyGroundTruth {
  std::vector<int32_t> matches0;  // [N0] index into image 1, kGtUnmatched or kGtIgnored
  std::vector<int32_t> matches1;  // [N1]
  // 1 where the keypoint projects inside the other image and is not occluded
  // there, matched or not: the "inside the overlap" visibility label.
  std::vector<uint8_t> in_view0;  // [N0]
  std::vector<uint8_t> in_view1;  // [N1]
  size_t NumMatches() const;
};

// H maps image-0 pixels to image-1 pixels (pixel centres at integers).
// A keypoint is "visible" (visibility label 1) exactly when it has a GT match.
HomographyGroundTruth ComputeHomographyGroundTruth(const ImageFeatures& features0, const ImageFeatures& features1,
                                                   const cv::Matx33d& h, const HomographyGroundTruthOptions& options);

// The same labels from given projections: p01[i] is keypoint i of image 0 in
// image 1 (pixel centres at integers), infinite where it is not visible there
// (occluded or behind the camera); p10 the other way.
HomographyGroundTruth ComputeProjectedGroundTruth(const ImageFeatures& features0, const ImageFeatures& features1,
                                                  const std::vector<cv::Point2d>& p01,
                                                  const std::vector<cv::Point2d>& p10,
                                                  const HomographyGroundTruthOptions& options);

struct MatchPrecisionRecall {
  size_t num_matches = 0;     // predicted
  size_t num_correct = 0;     // predicted and within match_threshold_px of the GT reprojection
  size_t num_gt_matches = 0;  // ground-truth correspondences
  size_t num_gt_recovered = 0;
  double Precision() const { return num_matches ? static_cast<double>(num_correct) / num_matches : 0.0; }
  double Recall() const { return num_gt_matches ? static_cast<double>(num_gt_recovered) / num_gt_matches : 0.0; }
};

// A predicted match is correct when H p0 lies within match_threshold_px of p1;
// recall counts the GT matches that the prediction reproduces exactly.
MatchPrecisionRecall EvaluateMatches(const ImageFeatures& features0, const ImageFeatures& features1,
                                     const PairMatches& matches, const cv::Matx33d& h,
                                     const HomographyGroundTruth& ground_truth,
                                     const HomographyGroundTruthOptions& options);

// Against the labels alone (pairs without a homography, e.g. rendered 3D
// pairs): a prediction is correct when it is the GT match; predictions from
// keypoints labelled kGtIgnored are not counted.
MatchPrecisionRecall EvaluateMatchesAgainstLabels(const PairMatches& matches,
                                                  const HomographyGroundTruth& ground_truth);

}  // namespace sceneglue
