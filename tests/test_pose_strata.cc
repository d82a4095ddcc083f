// Difficulty strata of the relative-pose evaluation (eval/pose_strata.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "eval/pose_auc.h"
#include "eval/pose_strata.h"
#include "util/error.h"

namespace sceneglue {
namespace {

RelativePosePair PairRotatedBy(double degrees, const Eigen::Vector3d& axis) {
  RelativePosePair p;
  p.T_0to1.topLeftCorner<3, 3>() = Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  p.T_0to1.topRightCorner<3, 1>() = Eigen::Vector3d(1, 0, 0);
  return p;
}

TEST(PoseStrata, RelativeRotationIsTheAngleOfTheGtRotation) {
  for (double deg : {0.0, 3.5, 47.0, 120.0, 179.0}) {
    EXPECT_NEAR(RelativeRotationDeg(PairRotatedBy(deg, {0.3, 1, -0.2})), deg, 1e-6) << deg;
  }
}

TEST(PoseStrata, TercilesSplitByRankWithTheSmallestRotationsFirst) {
  const std::vector<double> values = {50, 10, 30, 70, 20, 60, 40, 80};  // 8 pairs: 2 / 3 / 3
  const std::vector<PoseStratum> strata = QuantileStrata(values, 3, StratumQuantity::kRotationDeg);
  ASSERT_EQ(strata.size(), 3u);
  EXPECT_EQ(strata[0].name, "narrowest third");
  EXPECT_EQ(strata[2].name, "widest third");
  EXPECT_EQ(strata[0].pairs, (std::vector<size_t>{1, 4}));
  EXPECT_EQ(strata[1].pairs, (std::vector<size_t>{2, 6, 0}));
  EXPECT_EQ(strata[2].pairs, (std::vector<size_t>{5, 3, 7}));
  EXPECT_DOUBLE_EQ(strata[0].lo, 10);
  EXPECT_DOUBLE_EQ(strata[0].hi, 20);
  EXPECT_DOUBLE_EQ(strata[2].lo, 60);
  EXPECT_DOUBLE_EQ(strata[2].hi, 80);
  // For overlaps the smallest values are the widest baselines.
  const std::vector<PoseStratum> overlap = QuantileStrata(values, 3, StratumQuantity::kOverlap);
  EXPECT_EQ(overlap[0].name, "widest third");
  EXPECT_EQ(overlap[2].name, "narrowest third");
  EXPECT_THROW(QuantileStrata(values, 0, StratumQuantity::kRotationDeg), Error);
}

TEST(PoseStrata, EachStratumIsSummarisedOnItsOwnPairsAndSmallOnesGetNoAuc) {
  RelativePoseEvalOptions options;
  options.seeds = {0};
  RelativePoseReport report;
  // Pair i has pose error i degrees and i + 1 matches, i correct.
  for (int i = 0; i < 6; ++i) {
    PairPoseResult p;
    p.num_matches = static_cast<size_t>(i + 1);
    p.precision = static_cast<double>(i) / (i + 1);
    p.errors_deg = {static_cast<double>(i)};
    report.pairs.push_back(p);
  }
  const std::vector<PoseStratum> strata =
      QuantileStrata({0, 1, 2, 3, 4, 5}, 2, StratumQuantity::kRotationDeg);  // {0,1,2} and {3,4,5}
  const std::vector<PoseStratumSummary> s = SummarizeStrata(report, strata, options, 3);
  ASSERT_EQ(s.size(), 2u);
  ASSERT_TRUE(s[0].has_auc);
  ASSERT_TRUE(s[1].has_auc);
  EXPECT_NEAR(s[0].auc_mean[0], ErrorAuc({0, 1, 2}, 5.0), 1e-12);
  EXPECT_NEAR(s[1].auc_mean[1], ErrorAuc({3, 4, 5}, 10.0), 1e-12);
  EXPECT_GT(s[0].auc_mean[0], s[1].auc_mean[0]);
  EXPECT_DOUBLE_EQ(s[0].mean_matches, 2.0);
  EXPECT_DOUBLE_EQ(s[1].mean_matches, 5.0);
  EXPECT_NEAR(s[1].mean_precision, (3.0 / 4 + 4.0 / 5 + 5.0 / 6) / 3, 1e-12);
  // Under the minimum the stratum reports its count only.
  const std::vector<PoseStratumSummary> small = SummarizeStrata(report, strata, options, 4);
  EXPECT_FALSE(small[0].has_auc);
  EXPECT_TRUE(small[0].auc_mean.empty());
  EXPECT_EQ(small[0].stratum.pairs.size(), 3u);
  EXPECT_DOUBLE_EQ(small[0].mean_matches, 2.0);
}

}  // namespace
}  // namespace sceneglue
