// Evaluation helpers: the exact error AUC and GT-homography datasets.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "eval/homography_dataset.h"
#include "eval/pose_auc.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

TEST(ErrorAuc, MatchesHandComputedAreas) {
  EXPECT_DOUBLE_EQ(ErrorAuc({0.0, 0.0}, 10.0), 1.0);
  EXPECT_DOUBLE_EQ(ErrorAuc({11.0, std::numeric_limits<double>::infinity()}, 10.0), 0.0);
  EXPECT_DOUBLE_EQ(ErrorAuc({5.0}, 10.0), 0.5);  // recall 0 until 5 px, then 1
  // Errors 2 and 6 of four pairs (two misses): 0 on [0,2), 1/4 on [2,6), 1/2 on [6,10].
  EXPECT_DOUBLE_EQ(ErrorAuc({6.0, 2.0, 20.0, std::numeric_limits<double>::infinity()}, 10.0),
                   (4 * 0.25 + 4 * 0.5) / 10.0);
  EXPECT_DOUBLE_EQ(ErrorAuc({}, 10.0), 0.0);
  EXPECT_THROW(ErrorAuc({1.0}, 0.0), Error);
}

TEST(HomographyDataset, LoadsTheThreeSharedLayouts) {
  const auto root = testing::SharedDir() / "data" / "homography";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "shared data not found: " << root;
  const auto hpatches = LoadHomographyDataset((root / "hpatches_v_churchill").string());
  ASSERT_EQ(hpatches.size(), 5u);
  EXPECT_EQ(hpatches[0].name1, "2.png");
  EXPECT_NEAR(hpatches[0].h(0, 0), 2.3594 / 1.0004, 1e-9);  // normalised by h33
  EXPECT_EQ(LoadHomographyDataset((root / "oxford_graf").string()).size(), 5u);
  const auto evd = LoadHomographyDataset((root / "evd").string());
  ASSERT_EQ(evd.size(), 15u);
  EXPECT_EQ(evd[0].name0, "1/adam.png");
  EXPECT_NEAR(evd[0].h(2, 2), 1.0, 1e-12);
  // The identity has zero corner error; a 2-px shift has 2 px.
  const cv::Matx33d shift(1, 0, 2, 0, 1, 0, 0, 0, 1);
  EXPECT_NEAR(MeanCornerError(shift, cv::Matx33d::eye(), 640, 480), 2.0, 1e-12);
  EXPECT_THROW(LoadHomographyDataset(root.string()), Error);  // no layout at the parent
}

}  // namespace
}  // namespace sceneglue
