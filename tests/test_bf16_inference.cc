// bf16 vs fp32 inference on the parity fixtures: the bf16 path must stay
// close to the fp32 one and keep most matches.
#include <gtest/gtest.h>

#include <filesystem>

#include "fixture_compare.h"
#include "matcher/precision.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/torch_utils.h"
#include "test_paths.h"

namespace sceneglue {
namespace {


TEST(Bf16Inference, StaysCloseToFloat32OnTheFixtures) {
  const auto dir = testing::FixturesDir();
  const auto weights = dir / "small_weights.safetensors";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "fixtures not found in " << dir;
  const SafetensorsFile io = SafetensorsFile::Read((dir / "small_io.safetensors").string());
  const MatchInput input = testing::InputFromFixture(io);

  torch::NoGradGuard no_grad;
  SceneGlueModel fp32 = LoadSceneGlueModel(weights.string());
  SceneGlueModel bf16 = LoadSceneGlueModel(weights.string());
  bf16->to(ScalarTypeOf(Precision::kBFloat16));
  const MatchOutput a = fp32->forward(input);
  const MatchOutput b = bf16->forward(input);
  ASSERT_EQ(b.matching_scores0.scalar_type(), torch::kFloat32);

  const double scores_dev = (a.log_assignment - b.log_assignment).abs().max().item<double>();
  const double visibility_dev = (a.visibility0 - b.visibility0).abs().max().item<double>();
  const int64_t fp32_matches = (a.matches0 >= 0).sum().item<int64_t>();
  const int64_t same = ((a.matches0 == b.matches0) & (a.matches0 >= 0)).sum().item<int64_t>();
  const double identical = static_cast<double>(same) / std::max<int64_t>(1, fp32_matches);
  std::cout << "[bf16] log_assignment max dev " << scores_dev << ", visibility max dev "
            << visibility_dev << ", identical matches " << same << "/" << fp32_matches << "\n";
  // bf16 keeps 8 mantissa bits (relative step 2^-8 = 0.4%). Through the two
  // blocks the log assignment (values up to ~12) drifts by ~0.1 (measured
  // 0.12); the fixture's smallest top-1/top-2 margin is 0.039 and its smallest
  // score-to-threshold distance 0.015, so a couple of the 11 matches may flip:
  // require 80% identical, and deviations at twice what was measured.
  EXPECT_LT(scores_dev, 0.25);
  EXPECT_LT(visibility_dev, 0.05);
  EXPECT_GE(identical, 0.8);
}

TEST(Bf16Inference, PrecisionNamesParseAndResolve) {
  EXPECT_EQ(ParsePrecision("bf16"), Precision::kBFloat16);
  EXPECT_EQ(ParsePrecision("fp32"), Precision::kFloat32);
  EXPECT_EQ(ParsePrecision("auto"), Precision::kAuto);
  EXPECT_THROW(ParsePrecision("fp8"), std::exception);
  EXPECT_NE(ResolvePrecision(Precision::kAuto), Precision::kAuto);
  EXPECT_EQ(ResolvePrecision(Precision::kFloat32), Precision::kFloat32);
}

}  // namespace
}  // namespace sceneglue
