// Pair-adaptive keypoint selection (matcher/candidate_keypoints.h): which
// keypoints the network sees, and the nn matches of the ones it does not.
// Exact on planted correspondences: image 1 holds noisy copies of a known
// subset of image 0's descriptors; the rest are independent random ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "features/random_features.h"
#include "matcher/candidate_keypoints.h"
#include "matcher/nn_matcher.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr int kDim = 128;

void Normalize(float* d) {
  double norm = 0;
  for (int k = 0; k < kDim; ++k) norm += d[k] * d[k];
  for (int k = 0; k < kDim; ++k) d[k] = static_cast<float>(d[k] / std::sqrt(norm));
}

// Image 1: `planted` keypoints whose descriptors are image 0's keypoints
// 0, 2, 4, ... with noise, then random ones; partner[i] = its keypoint in image 1.
struct PlantedPair {
  ImageFeatures f0, f1;
  std::vector<int32_t> partner;  // [N0]
};

PlantedPair MakePlantedPair(int n0, int n1, int planted, double noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  PlantedPair p;
  p.f0 = RandomImageFeatures(n0, 640, 480, kDim, rng);
  p.f1 = RandomImageFeatures(n1, 640, 480, kDim, rng);
  p.partner.assign(n0, -1);
  std::normal_distribution<float> gauss(0.0f, static_cast<float>(noise));
  // Planted in reverse order so that indices differ between the images.
  for (int k = 0; k < planted; ++k) {
    const int i = 2 * k, j = n1 - 1 - k;
    float* d = &p.f1.descriptors[static_cast<size_t>(j) * kDim];
    for (int c = 0; c < kDim; ++c)
      d[c] = std::max(0.0f, p.f0.descriptors[static_cast<size_t>(i) * kDim + c] + gauss(rng));
    Normalize(d);
    p.partner[i] = j;
  }
  return p;
}

double Dot(const ImageFeatures& a, int i, const ImageFeatures& b, int j) {
  double s = 0;
  for (int c = 0; c < kDim; ++c)
    s += a.descriptors[static_cast<size_t>(i) * kDim + c] * b.descriptors[static_cast<size_t>(j) * kDim + c];
  return s;
}

TEST(CandidateKeypoints, KeepHighestScoresHonoursBudgetThresholdAndTies) {
  const std::vector<float> scores = {0.5f, 0.9f, 0.1f, 0.9f, 0.7f, 0.3f};
  EXPECT_EQ(KeepHighestScores(scores, 3, -1).indices, (std::vector<int32_t>{1, 3, 4}));
  EXPECT_EQ(KeepHighestScores(scores, 1, -1).indices, (std::vector<int32_t>{1})) << "ties: the lower index";
  EXPECT_EQ(KeepHighestScores(scores, 0, 0.4).indices, (std::vector<int32_t>{0, 1, 3, 4})) << "no cap, a floor";
  EXPECT_EQ(KeepHighestScores(scores, 2, 0.95).indices.size(), 0u);
  EXPECT_TRUE(KeepHighestScores(scores, 10, -1).IsAll());
}

TEST(CandidateKeypoints, KeepsThePlantedPartnersAndTheirBestSimilarities) {
  const PlantedPair p = MakePlantedPair(600, 500, 150, 0.02, 7);
  CandidateSelectionOptions o;
  o.budget = 150;
  o.bf16 = false;
  const CandidateSelection s = SelectCandidateKeypoints(p.f0, p.f1, o);
  std::vector<int32_t> planted0, planted1;
  for (int i = 0; i < 600; ++i) {
    if (p.partner[i] >= 0) planted0.push_back(i), planted1.push_back(p.partner[i]);
  }
  std::sort(planted1.begin(), planted1.end());
  EXPECT_EQ(s.kept0.indices, planted0) << "the budget goes to the keypoints with a partner";
  EXPECT_EQ(s.kept1.indices, planted1);
  // Best similarities equal a brute-force maximum.
  for (int i = 0; i < 600; i += 37) {
    double best = -1;
    for (int j = 0; j < 500; ++j) best = std::max(best, Dot(p.f0, i, p.f1, j));
    EXPECT_NEAR(s.best_similarity0[i], best, 1e-4) << "keypoint " << i;
  }
  for (int j = 0; j < 500; j += 41) {
    double best = -1;
    for (int i = 0; i < 600; ++i) best = std::max(best, Dot(p.f0, i, p.f1, j));
    EXPECT_NEAR(s.best_similarity1[j], best, 1e-4) << "keypoint " << j;
  }
  // A similarity floor alone (no cap): the planted ones, fewer for a pair that overlaps less.
  o.budget = 0;
  o.min_similarity = 0.95;
  EXPECT_EQ(SelectCandidateKeypoints(p.f0, p.f1, o).kept0.indices, planted0);
  // bf16 GEMM (where native, else float32): the same choice on these well-separated scores.
  o.bf16 = true;
  EXPECT_EQ(SelectCandidateKeypoints(p.f0, p.f1, o).kept0.indices, planted0);
}

TEST(CandidateKeypoints, LeftOutKeypointsGetTheNnMatchesOfTheFullPair) {
  // More planted partners than the budget: the left-out ones must come back from nn.
  const PlantedPair p = MakePlantedPair(2500, 2200, 400, 0.01, 11);  // > one tile of rows
  CandidateSelectionOptions o;
  o.budget = 100;
  o.bf16 = false;
  o.nn_ratio = 0.9;
  const CandidateSelection s = SelectCandidateKeypoints(p.f0, p.f1, o);
  ASSERT_EQ(s.left_out_matches0.size(), 2500u);
  NearestNeighborOptions nn;
  nn.mutual_check = true;
  nn.ratio_threshold = 0.9;
  const PairMatches reference = MatchNearestNeighbor(p.f0, p.f1, nn);
  const std::set<int32_t> kept0(s.kept0.indices.begin(), s.kept0.indices.end());
  const std::set<int32_t> kept1(s.kept1.indices.begin(), s.kept1.indices.end());
  int planted_beyond_budget = 0, recovered = 0;
  for (int i = 0; i < 2500; ++i) {
    const int32_t j = reference.matches0[i];
    const bool left_out = j >= 0 && !kept0.count(i) && !kept1.count(j);
    EXPECT_EQ(s.left_out_matches0[i], left_out ? j : -1) << "keypoint " << i;
    if (p.partner[i] >= 0 && !kept0.count(i) && !kept1.count(p.partner[i])) {
      ++planted_beyond_budget;
      if (s.left_out_matches0[i] == p.partner[i]) ++recovered;
    }
  }
  EXPECT_GE(planted_beyond_budget, 250) << "most planted pairs lie beyond the budget of 100 on both sides";
  EXPECT_GT(recovered, 0.9 * planted_beyond_budget) << "the planted pairs beyond the budget come back from nn";

  // AddLeftOutMatches keeps the network's matches and adds nn's.
  PairMatches network;
  network.matches0.assign(2500, -1);
  network.scores0.assign(2500, 0.0f);
  const int32_t i0 = s.kept0.indices[0], j0 = s.kept1.indices[1];  // a (wrong) network match
  network.matches0[i0] = j0;
  network.scores0[i0] = 0.5f;
  AddLeftOutMatches(s, network);
  EXPECT_EQ(network.matches0[i0], j0);
  for (int i = 0; i < 2500; ++i) {
    if (s.left_out_matches0[i] < 0 || i == i0 || s.left_out_matches0[i] == j0) continue;
    EXPECT_EQ(network.matches0[i], s.left_out_matches0[i]);
    EXPECT_NEAR(network.scores0[i], reference.scores0[i], 1e-5) << "nn's score (1 + s) / 2";
  }
  int targets_j0 = 0;
  for (const int32_t j : network.matches0) targets_j0 += j == j0;
  EXPECT_EQ(targets_j0, 1) << "no keypoint of image 1 gets two partners";
}

TEST(CandidateKeypoints, RejectsBadOptionsAndMismatchedDescriptors) {
  CandidateSelectionOptions o;
  o.nn_ratio = 1.5;
  EXPECT_THROW(o.Check(), Error);
  o.nn_ratio = 0;
  o.min_similarity = 2;
  EXPECT_THROW(o.Check(), Error);
  std::mt19937_64 rng(3);
  const ImageFeatures a = RandomImageFeatures(10, 64, 64, kDim, rng);
  const ImageFeatures b = RandomImageFeatures(10, 64, 64, 64, rng);
  EXPECT_THROW(SelectCandidateKeypoints(a, b, CandidateSelectionOptions{}), Error);
  // Empty images: nothing kept, nothing thrown.
  ImageFeatures empty;
  empty.descriptor_dim = kDim;
  const CandidateSelection none = SelectCandidateKeypoints(empty, a, CandidateSelectionOptions{});
  EXPECT_TRUE(none.kept0.indices.empty());
}

}  // namespace
}  // namespace sceneglue
