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
  std::cout << "[bf16] log_assignment max dev " << scores_dev << ", visibility max dev " << visibility_dev
            << ", identical matches " << same << "/" << fp32_matches << "\n";
  // bf16 keeps 8 mantissa bits (relative step 2^-8 = 0.4%). Through the two
  // blocks the log assignment (values up to ~12) drifts by ~0.1 (measured
  // 0.12); the fixture's smallest top-1/top-2 margin is 0.039 and its smallest
  // score-to-threshold distance 0.015, so a couple of the 11 matches may flip:
  // require 80% identical, and deviations at twice what was measured.
  EXPECT_LT(scores_dev, 0.25);
  EXPECT_LT(visibility_dev, 0.05);
  EXPECT_GE(identical, 0.8);
}

// bf16 inference keeps the blocks' residual stream in float32 (each block's
// update is rounded to bf16, the accumulated state is not: on fountain-P11 the
// largest assignment-score difference to float32 fell from 0.039 to 0.029);
// with autograd on (training) the stream stays in the compute type.
TEST(Bf16Inference, ResidualStreamIsFloat32AtInferenceOnly) {
  SceneGlueConfig config;
  config.descriptor_dim = 64;
  config.embed_dim = {64, 64};
  config.depths = {2};
  torch::manual_seed(3);
  SceneGlueModel model(config);
  model->to(torch::kBFloat16);
  auto* pf = model->named_modules()["gnn.PF"]->as<SceneTokenTransformerImpl>();
  ASSERT_NE(pf, nullptr);
  const torch::Tensor desc0 = torch::randn({1, 64, 50}).to(torch::kBFloat16);
  const torch::Tensor desc1 = torch::randn({1, 64, 40}).to(torch::kBFloat16);
  {
    torch::NoGradGuard no_grad;
    const auto [x0, x1, t0, t1] = pf->forward(desc0, desc1);
    EXPECT_EQ(x0.scalar_type(), torch::kFloat32);
    EXPECT_EQ(t1.scalar_type(), torch::kFloat32);
    // The rest of the model reads the float32 stream.
    MatchInput input;
    input.keypoints0 = torch::rand({1, 50, 2}) * 100;
    input.keypoints1 = torch::rand({1, 40, 2}) * 100;
    input.scores0 = torch::rand({1, 50});
    input.scores1 = torch::rand({1, 40});
    input.descriptors0 = desc0.to(torch::kFloat32);
    input.descriptors1 = desc1.to(torch::kFloat32);
    input.height0 = input.height1 = 100;
    input.width0 = input.width1 = 100;
    const MatchOutput out = model->forward(input);
    EXPECT_EQ(out.log_assignment.scalar_type(), torch::kFloat32);
    EXPECT_TRUE(torch::isfinite(out.visibility0).all().item<bool>());
  }
  const auto [x0, x1, t0, t1] = pf->forward(desc0, desc1);
  EXPECT_EQ(x0.scalar_type(), torch::kBFloat16);
}

// ToInferencePrecision(bf16) keeps the wave encoder's phase map and the
// dustbin score in float32: the phase equals the float32 model's, the other
// maps run in bf16, and the assignment is closer to float32 than with every
// module in bf16 (fountain-P11: largest score difference 0.0285 -> 0.0149,
// docs/BENCHMARKS.md).
TEST(Bf16Inference, PhaseAndDustbinStayFloat32) {
  const auto dir = testing::FixturesDir();
  const auto weights = dir / "small_weights.safetensors";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "fixtures not found in " << dir;
  const MatchInput input = testing::InputFromFixture(SafetensorsFile::Read((dir / "small_io.safetensors").string()));
  torch::NoGradGuard no_grad;
  SceneGlueModel fp32 = LoadSceneGlueModel(weights.string());
  SceneGlueModel bf16 = LoadSceneGlueModel(weights.string());
  SceneGlueModel all_bf16 = LoadSceneGlueModel(weights.string());
  bf16->ToInferencePrecision(torch::kBFloat16);
  all_bf16->to(torch::kBFloat16);
  const auto params = bf16->named_parameters();
  EXPECT_EQ(params["wave_kenc.theta_proj.0.weight"].scalar_type(), torch::kFloat32);
  EXPECT_EQ(params["wave_kenc.x_proj.0.weight"].scalar_type(), torch::kBFloat16);
  EXPECT_EQ(params["final_proj.weight"].scalar_type(), torch::kBFloat16);
  EXPECT_EQ(params["bin_score"].scalar_type(), torch::kFloat32);
  std::map<std::string, torch::Tensor> recorded_fp32, recorded_bf16;
  const MatchOutput a = fp32->forward(input, Recorder(&recorded_fp32));
  const MatchOutput b = bf16->forward(input, Recorder(&recorded_bf16));
  const MatchOutput c = all_bf16->forward(input);
  EXPECT_LT((recorded_bf16.at("wave_theta0") - recorded_fp32.at("wave_theta0")).abs().max().item<double>(), 1e-5);
  const double input_stage_fp32 = (a.log_assignment - b.log_assignment).abs().max().item<double>();
  const double everything_bf16 = (a.log_assignment - c.log_assignment).abs().max().item<double>();
  std::cout << "[bf16] log_assignment max dev: phase and dustbin fp32 " << input_stage_fp32 << ", all bf16 "
            << everything_bf16 << "\n";
  EXPECT_LT(input_stage_fp32, everything_bf16);
  // Issue #15's gate in probability terms: assignment entries within 0.02 of float32.
  const int64_t m = a.matches0.size(1), n = a.matches1.size(1);
  const double probability_dev =
      (a.log_assignment.slice(1, 0, m).slice(2, 0, n).exp() - b.log_assignment.slice(1, 0, m).slice(2, 0, n).exp())
          .abs()
          .max()
          .item<double>();
  std::cout << "[bf16] assignment max dev " << probability_dev << "\n";
  EXPECT_LT(probability_dev, 0.02);
  EXPECT_TRUE(torch::equal(a.matches0, b.matches0));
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
