#include "matcher/nn_matcher.h"

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "util/error.h"

namespace sceneglue {

void NearestNeighborOptions::Check() const {
  SG_CHECK(ratio_threshold >= 0 && ratio_threshold <= 1, "nn matcher: ratio_threshold must lie in [0, 1], got ",
           ratio_threshold);
  SG_CHECK(distance_threshold >= 0 && distance_threshold <= 2,
           "nn matcher: distance_threshold must lie in [0, 2], got ", distance_threshold);
  SG_CHECK(flann_trees > 0 && flann_checks > 0, "nn matcher: flann_trees and flann_checks must be > 0");
}

PairMatches MatchNearestNeighbor(const ImageFeatures& features0, const ImageFeatures& features1,
                                 const NearestNeighborOptions& options) {
  options.Check();
  features0.Check("nn matcher image 0");
  features1.Check("nn matcher image 1");
  const int n0 = static_cast<int>(features0.Size());
  const int n1 = static_cast<int>(features1.Size());
  PairMatches out;
  out.matches0.assign(n0, -1);
  out.scores0.assign(n0, 0.f);
  if (n0 == 0 || n1 == 0) return out;
  SG_CHECK(features0.descriptor_dim == features1.descriptor_dim, "nn matcher: descriptor dimensions differ (",
           features0.descriptor_dim, " vs ", features1.descriptor_dim, ")");
  const int dim = features0.descriptor_dim;
  const cv::Mat d0(n0, dim, CV_32F, const_cast<float*>(features0.descriptors.data()));
  const cv::Mat d1(n1, dim, CV_32F, const_cast<float*>(features1.descriptors.data()));
  std::vector<int> best0(n0, -1), best1(n1, -1);
  std::vector<float> first(n0, -2.f), second(n0, -2.f), best_col(n1, -2.f);
  if (options.use_flann) {
    // OpenCV reports L2 distances (it takes the root of FLANN's squared ones);
    // for unit vectors d^2 = 2 - 2 sim.
    const cv::FlannBasedMatcher flann(cv::makePtr<cv::flann::KDTreeIndexParams>(options.flann_trees),
                                      cv::makePtr<cv::flann::SearchParams>(options.flann_checks));
    std::vector<std::vector<cv::DMatch>> forward, backward;
    flann.knnMatch(d0, d1, forward, std::min(2, n1));
    flann.knnMatch(d1, d0, backward, 1);
    auto sim = [](float d) { return 1.f - 0.5f * d * d; };
    for (int i = 0; i < n0; ++i) {
      if (forward[i].empty()) continue;
      best0[i] = forward[i][0].trainIdx;
      first[i] = sim(forward[i][0].distance);
      if (forward[i].size() > 1) second[i] = sim(forward[i][1].distance);
    }
    for (int j = 0; j < n1; ++j) {
      if (!backward[j].empty()) best1[j] = backward[j][0].trainIdx;
    }
  }
  cv::Mat similarity;  // [N0 x N1]
  if (!options.use_flann) cv::gemm(d0, d1, 1.0, cv::noArray(), 0.0, similarity, cv::GEMM_2_T);
  for (int i = 0; i < n0 && !options.use_flann; ++i) {
    const float* row = similarity.ptr<float>(i);
    for (int j = 0; j < n1; ++j) {
      const float s = row[j];
      if (s > first[i]) {
        second[i] = first[i];
        first[i] = s;
        best0[i] = j;
      } else if (s > second[i]) {
        second[i] = s;
      }
      if (s > best_col[j]) {
        best_col[j] = s;
        best1[j] = i;
      }
    }
  }
  auto distance = [](float sim) { return std::sqrt(std::max(0.f, 2.f - 2.f * sim)); };
  for (int i = 0; i < n0; ++i) {
    const int j = best0[i];
    if (j < 0) continue;
    if (options.mutual_check && best1[j] != i) continue;
    if (options.ratio_threshold > 0 && n1 > 1 && distance(first[i]) > options.ratio_threshold * distance(second[i]))
      continue;
    if (options.distance_threshold > 0 && distance(first[i]) > options.distance_threshold) continue;
    out.matches0[i] = j;
    out.scores0[i] = 0.5f * (1.f + first[i]);
  }
  return out;
}

}  // namespace sceneglue
