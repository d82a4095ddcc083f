#include "eval/homography_ground_truth.h"

#include <cmath>
#include <limits>

#include "util/error.h"

namespace sceneglue {
namespace {

std::vector<cv::Point2d> Project(const ImageFeatures& f, const cv::Matx33d& h) {
  std::vector<cv::Point2d> out(f.Size());
  for (size_t i = 0; i < f.Size(); ++i) {
    const cv::Vec3d q = h * cv::Vec3d(f.keypoints[2 * i], f.keypoints[2 * i + 1], 1.0);
    out[i] = q[2] > 0 ? cv::Point2d(q[0] / q[2], q[1] / q[2])
                      : cv::Point2d(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  }
  return out;
}

bool Inside(const cv::Point2d& p, int width, int height) {
  // Pixel centres at integers: the image covers [-0.5, W-0.5] x [-0.5, H-0.5].
  return p.x >= -0.5 && p.y >= -0.5 && p.x <= width - 0.5 && p.y <= height - 0.5;
}

// For each projected point: nearest keypoint of `target` and its distance.
void Nearest(const std::vector<cv::Point2d>& projected, const ImageFeatures& target, std::vector<int32_t>* index,
             std::vector<double>* distance) {
  index->assign(projected.size(), -1);
  distance->assign(projected.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < projected.size(); ++i) {
    for (size_t j = 0; j < target.Size(); ++j) {
      const double dx = projected[i].x - target.keypoints[2 * j];
      const double dy = projected[i].y - target.keypoints[2 * j + 1];
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d < (*distance)[i]) {
        (*distance)[i] = d;
        (*index)[i] = static_cast<int32_t>(j);
      }
    }
  }
}

}  // namespace

void HomographyGroundTruthOptions::Check() const {
  SG_CHECK(match_threshold_px > 0, "ground truth: match_threshold_px must be > 0");
  SG_CHECK(unmatched_threshold_px >= match_threshold_px,
           "ground truth: unmatched_threshold_px must be >= match_threshold_px");
}

size_t HomographyGroundTruth::NumMatches() const {
  size_t count = 0;
  for (int32_t m : matches0) count += m >= 0;
  return count;
}

HomographyGroundTruth ComputeHomographyGroundTruth(const ImageFeatures& features0, const ImageFeatures& features1,
                                                   const cv::Matx33d& h, const HomographyGroundTruthOptions& options) {
  return ComputeProjectedGroundTruth(features0, features1, Project(features0, h), Project(features1, h.inv()), options);
}

HomographyGroundTruth ComputeProjectedGroundTruth(const ImageFeatures& features0, const ImageFeatures& features1,
                                                  const std::vector<cv::Point2d>& p01,
                                                  const std::vector<cv::Point2d>& p10,
                                                  const HomographyGroundTruthOptions& options) {
  options.Check();
  SG_CHECK(p01.size() == features0.Size() && p10.size() == features1.Size(), "ground truth: ", p01.size(), " and ",
           p10.size(), " projections for ", features0.Size(), " and ", features1.Size(), " keypoints");
  std::vector<int32_t> nn01, nn10;
  std::vector<double> d01, d10;
  Nearest(p01, features1, &nn01, &d01);
  Nearest(p10, features0, &nn10, &d10);

  HomographyGroundTruth gt;
  auto label = [&](const std::vector<cv::Point2d>& projected, const std::vector<int32_t>& nn,
                   const std::vector<double>& d, const std::vector<int32_t>& reverse_nn, int width, int height,
                   std::vector<int32_t>* out, std::vector<uint8_t>* in_view) {
    out->assign(projected.size(), kGtIgnored);
    in_view->assign(projected.size(), 0);
    for (size_t i = 0; i < projected.size(); ++i) {
      const bool mutual = nn[i] >= 0 && reverse_nn[nn[i]] == static_cast<int32_t>(i);
      (*in_view)[i] = Inside(projected[i], width, height);  // occluded points project to infinity
      if (!(*in_view)[i] || d[i] > options.unmatched_threshold_px) {
        (*out)[i] = kGtUnmatched;
      } else if (mutual && d[i] <= options.match_threshold_px) {
        (*out)[i] = nn[i];
      }
    }
  };
  label(p01, nn01, d01, nn10, features1.width, features1.height, &gt.matches0, &gt.in_view0);
  label(p10, nn10, d10, nn01, features0.width, features0.height, &gt.matches1, &gt.in_view1);
  // Keep the two sides consistent: a match must be a match from both ends.
  for (size_t i = 0; i < gt.matches0.size(); ++i) {
    const int32_t j = gt.matches0[i];
    if (j >= 0 && gt.matches1[j] != static_cast<int32_t>(i)) gt.matches0[i] = kGtIgnored;
  }
  for (size_t j = 0; j < gt.matches1.size(); ++j) {
    const int32_t i = gt.matches1[j];
    if (i >= 0 && gt.matches0[i] != static_cast<int32_t>(j)) gt.matches1[j] = kGtIgnored;
  }
  return gt;
}

MatchPrecisionRecall EvaluateMatches(const ImageFeatures& features0, const ImageFeatures& features1,
                                     const PairMatches& matches, const cv::Matx33d& h,
                                     const HomographyGroundTruth& ground_truth,
                                     const HomographyGroundTruthOptions& options) {
  SG_CHECK(matches.matches0.size() == features0.Size(), "evaluate matches: ", matches.matches0.size(),
           " match entries for ", features0.Size(), " keypoints");
  MatchPrecisionRecall result;
  const std::vector<cv::Point2d> p01 = Project(features0, h);
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    const int32_t j = matches.matches0[i];
    if (j < 0) continue;
    SG_CHECK(static_cast<size_t>(j) < features1.Size(), "evaluate matches: match ", i, " -> ", j, " is out of range");
    ++result.num_matches;
    const double dx = p01[i].x - features1.keypoints[2 * j];
    const double dy = p01[i].y - features1.keypoints[2 * j + 1];
    if (std::sqrt(dx * dx + dy * dy) <= options.match_threshold_px) ++result.num_correct;
    if (ground_truth.matches0[i] == j) ++result.num_gt_recovered;
  }
  result.num_gt_matches = ground_truth.NumMatches();
  return result;
}

MatchPrecisionRecall EvaluateMatchesAgainstLabels(const PairMatches& matches,
                                                  const HomographyGroundTruth& ground_truth) {
  SG_CHECK(matches.matches0.size() == ground_truth.matches0.size(), "evaluate matches: ", matches.matches0.size(),
           " match entries for ", ground_truth.matches0.size(), " labels");
  MatchPrecisionRecall result;
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    const int32_t j = matches.matches0[i];
    if (j < 0 || ground_truth.matches0[i] == kGtIgnored) continue;
    ++result.num_matches;
    if (ground_truth.matches0[i] == j) {
      ++result.num_correct;
      ++result.num_gt_recovered;
    }
  }
  result.num_gt_matches = ground_truth.NumMatches();
  return result;
}

}  // namespace sceneglue
