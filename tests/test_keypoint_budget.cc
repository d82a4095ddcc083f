// The keypoint budget: which keypoints it keeps, and that matches made on the
// kept keypoints come back with the full images' indices (through the same
// MakePairMatcher that match, colmap-match and sfm use).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "features/keypoint_budget.h"
#include "features/random_features.h"
#include "pipelines/match.h"
#include "util/error.h"

namespace sceneglue {
namespace {

ImageFeatures FeaturesWithScores(const std::vector<float>& scores, const std::vector<float>& scales) {
  ImageFeatures f;
  f.width = 100;
  f.height = 80;
  f.descriptor_dim = 2;
  for (size_t i = 0; i < scores.size(); ++i) {
    f.keypoints.insert(f.keypoints.end(), {static_cast<float>(i), 1.0f});
    f.descriptors.insert(f.descriptors.end(), {static_cast<float>(i), 0.0f});
  }
  f.scores = scores;
  f.scales = scales;
  return f;
}

TEST(KeypointBudget, KeepsTheHighestScoresInIndexOrder) {
  const ImageFeatures f = FeaturesWithScores({0.1f, 0.9f, 0.5f, 0.7f, 0.2f}, {});
  const KeptKeypoints kept = SelectStrongestKeypoints(f, 3);
  EXPECT_EQ(kept.indices, (std::vector<int32_t>{1, 2, 3}));
  EXPECT_FALSE(kept.IsAll());
  const ImageFeatures subset = SubsetFeatures(f, kept);
  subset.Check("subset");
  EXPECT_EQ(subset.scores, (std::vector<float>{0.9f, 0.5f, 0.7f}));
  EXPECT_EQ(subset.keypoints, (std::vector<float>{1, 1, 2, 1, 3, 1}));
  EXPECT_EQ(subset.descriptors, (std::vector<float>{1, 0, 2, 0, 3, 0}));
}

TEST(KeypointBudget, EqualScoresAreRankedByScaleThenIndex) {
  // COLMAP's database gives every keypoint the same score.
  const ImageFeatures f = FeaturesWithScores({0.5f, 0.5f, 0.5f, 0.5f, 0.5f}, {1.0f, 4.0f, 2.0f, 4.0f, 3.0f});
  EXPECT_EQ(SelectStrongestKeypoints(f, 3).indices, (std::vector<int32_t>{1, 3, 4}));
  EXPECT_EQ(SelectStrongestKeypoints(f, 1).indices, (std::vector<int32_t>{1}));
  const ImageFeatures no_scales = FeaturesWithScores({0.5f, 0.5f, 0.5f, 0.5f}, {});
  EXPECT_EQ(SelectStrongestKeypoints(no_scales, 2).indices, (std::vector<int32_t>{0, 1}));
}

TEST(KeypointBudget, ZeroOrLargeBudgetKeepsAll) {
  const ImageFeatures f = FeaturesWithScores({0.1f, 0.9f, 0.5f}, {});
  for (size_t budget : {0, 3, 10}) {
    const KeptKeypoints kept = SelectStrongestKeypoints(f, budget);
    EXPECT_TRUE(kept.IsAll()) << budget;
    EXPECT_EQ(SubsetFeatures(f, kept).scores, f.scores);
  }
}

TEST(KeypointBudget, ExpandMapsIndicesBackAndLeavesDroppedUnmatched) {
  KeptKeypoints kept0{{1, 4}, 6}, kept1{{0, 2, 5}, 7};
  PairMatches subset;
  subset.matches0 = {2, -1};
  subset.scores0 = {0.8f, 0.1f};
  subset.visibility0 = {0.9f, 0.2f};
  subset.visibility1 = {0.3f, 0.4f, 0.7f};
  subset.num_pruned0 = 1;  // the matcher's own pruning, counted within the budget
  subset.num_pruned1 = 2;
  const PairMatches full = ExpandSubsetMatches(subset, kept0, kept1);
  EXPECT_EQ(full.matches0, (std::vector<int32_t>{-1, 5, -1, -1, -1, -1}));
  EXPECT_EQ(full.scores0, (std::vector<float>{0, 0.8f, 0, 0, 0.1f, 0}));
  EXPECT_EQ(full.visibility0, (std::vector<float>{0, 0.9f, 0, 0, 0.2f, 0}));
  EXPECT_EQ(full.visibility1, (std::vector<float>{0.3f, 0, 0.4f, 0, 0, 0.7f, 0}));
  EXPECT_EQ(full.num_pruned0, 1u);
  EXPECT_EQ(full.num_pruned1, 2u);
  subset.matches0 = {3, -1};  // image 1 kept only 3
  EXPECT_THROW(ExpandSubsetMatches(subset, kept0, kept1), Error);
  EXPECT_THROW(SubsetFeatures(FeaturesWithScores({0.1f}, {}), kept0), Error);
}

// Image 1 is image 0 with its keypoints shuffled: nn finds every keypoint's
// twin. With a budget, exactly the strongest keypoints are matched, to their
// twins' indices in the full image 1.
TEST(KeypointBudget, PairMatcherMatchesOnlyTheStrongestWithFullIndices) {
  std::mt19937_64 rng(7);
  const ImageFeatures a = RandomImageFeatures(300, 640, 480, 128, rng);
  std::vector<int32_t> twin(a.Size());  // a's i is b's twin[i]
  std::iota(twin.begin(), twin.end(), 0);
  std::shuffle(twin.begin(), twin.end(), rng);
  ImageFeatures b = a;
  for (size_t i = 0; i < a.Size(); ++i) {
    const size_t j = twin[i];
    b.scores[j] = a.scores[i];
    std::copy_n(a.keypoints.begin() + 2 * i, 2, b.keypoints.begin() + 2 * j);
    std::copy_n(a.descriptors.begin() + 128 * i, 128, b.descriptors.begin() + 128 * j);
  }
  MatchOptions options;
  options.matcher = MatcherKind::kNearestNeighbor;
  const PairMatches all = MakePairMatcher(options)(a, b);
  ASSERT_EQ(all.NumMatches(), a.Size());

  options.keypoint_budget = 100;
  const PairMatches budget = MakePairMatcher(options)(a, b);
  ASSERT_EQ(budget.matches0.size(), a.Size());
  const KeptKeypoints kept = SelectStrongestKeypoints(a, 100);
  std::vector<bool> is_kept(a.Size(), false);
  for (int32_t i : kept.indices) is_kept[i] = true;
  size_t matched = 0;
  for (size_t i = 0; i < a.Size(); ++i) {
    if (is_kept[i]) {
      EXPECT_EQ(budget.matches0[i], twin[i]) << i;
      ++matched;
    } else {
      EXPECT_EQ(budget.matches0[i], -1) << i;
    }
  }
  EXPECT_EQ(matched, 100u);
  MatchOptions no_budget = options;
  no_budget.keypoint_budget = 0;
  EXPECT_NE(MatchOptionsSignature(options), MatchOptionsSignature(no_budget));  // a resume must not mix budgets
}

}  // namespace
}  // namespace sceneglue
