// The network's structure: parameter counts of the official configs per
// module, key names, config parsing and validation, and edge-case inputs.
#include <gtest/gtest.h>

#include <functional>

#include "matcher/baseline_init.h"
#include "matcher/optimal_transport.h"
#include "matcher/sceneglue_model.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/superpoint_ms.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

int64_t CountParameters(const torch::nn::Module& module, const std::string& prefix = "") {
  int64_t count = 0;
  for (const auto& item : module.named_parameters()) {
    if (item.key().rfind(prefix, 0) == 0) count += item.value().numel();
  }
  return count;
}

// The fixture's `small` config (64-d) with `layers` blocks.
SceneGlueConfig SmallConfig(int layers) {
  SceneGlueConfig config;
  config.descriptor_dim = 64;
  config.embed_dim = {64, 64};
  config.depths = {layers};
  return config;
}

TEST(ModelStructure, DefaultConfigHasTheOfficialParameterCounts) {
  // Numbers from the fixture README (sum of parameters of the official model).
  SceneGlueModel model(SceneGlueConfig{});
  EXPECT_EQ(CountParameters(*model), 9723337);
  EXPECT_EQ(CountParameters(*model, "wave_kenc."), 1351680);
  EXPECT_EQ(CountParameters(*model, "gnn.PF.group_token"), 512);
  EXPECT_EQ(CountParameters(*model, "gnn.PF.blocks."), 7103232);
  EXPECT_EQ(CountParameters(*model, "gnn.PF.blocks.0."), 789248);
  EXPECT_EQ(CountParameters(*model, "gnn.grouping."), 1202120);
  EXPECT_EQ(CountParameters(*model, "final_proj."), 65792);
  int64_t buffers = 0;
  for (const auto& b : model->named_buffers()) buffers += b.value().numel();
  EXPECT_EQ(buffers, 4868);  // BatchNorm buffers incl. 3 num_batches_tracked scalars
  EXPECT_EQ(model->named_parameters().size() + model->named_buffers().size(), 200u);
}

TEST(ModelStructure, SmallConfigAndSuperPointCounts) {
  SceneGlueModel model(SmallConfig(2));
  EXPECT_EQ(CountParameters(*model), 270377);
  SuperPointMS superpoint(SuperPointConfig{});
  EXPECT_EQ(CountParameters(*superpoint), 1457025);
}

bool HasKeyWithPrefix(const torch::nn::Module& module, const std::string& prefix) {
  for (const auto& item : module.named_parameters()) {
    if (item.key().rfind(prefix, 0) == 0) return true;
  }
  return false;
}

MatchInput RandomInput(int64_t channels, int64_t m, int64_t n) {
  torch::manual_seed(7);
  MatchInput input;
  input.keypoints0 = torch::rand({1, m, 2}) * 60;
  input.keypoints1 = torch::rand({1, n, 2}) * 60;
  input.scores0 = torch::rand({1, m});
  input.scores1 = torch::rand({1, n});
  input.descriptors0 = torch::nn::functional::normalize(torch::randn({1, channels, m}),
                                                        torch::nn::functional::NormalizeFuncOptions().dim(1));
  input.descriptors1 = torch::nn::functional::normalize(torch::randn({1, channels, n}),
                                                        torch::nn::functional::NormalizeFuncOptions().dim(1));
  input.height0 = input.width0 = input.height1 = input.width1 = 64;
  return input;
}

// Each ablation switch swaps exactly its module, the variants run, and their
// weight files load back (config in the metadata) to the same outputs.
TEST(ModelVariants, AblationSwitchesSwapTheirModulesAndRoundTripThroughWeightFiles) {
  struct Variant {
    std::string name;
    std::function<void(SceneGlueConfig&)> apply;
    std::string present, absent;  // a parameter prefix that must (not) exist
  };
  const std::vector<Variant> variants = {
      {"serial", [](SceneGlueConfig& c) { c.attention = "serial"; }, "gnn.PF.blocks.1.cross_attn.proj.0.",
       "gnn.PF.blocks.0.merge."},
      {"mlp", [](SceneGlueConfig& c) { c.position_encoder = "mlp"; }, "kenc.encoder.0.", "wave_kenc."},
      {"novis", [](SceneGlueConfig& c) { c.visibility_decoder = false; }, "gnn.PF.group_token", "gnn.grouping."},
      {"width96",
       [](SceneGlueConfig& c) {
         c.embed_dim = {96, 96};
       },
       "input_proj.", "no-such-module."},
  };
  const MatchInput input = RandomInput(64, 12, 15);
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    SceneGlueConfig config = SmallConfig(2);
    v.apply(config);
    SceneGlueModel model(config);
    EXPECT_TRUE(HasKeyWithPrefix(*model, v.present));
    EXPECT_FALSE(HasKeyWithPrefix(*model, v.absent));
    EXPECT_TRUE(HasKeyWithPrefix(*model, "final_proj."));
    model->eval();
    torch::NoGradGuard no_grad;
    const MatchOutput out = model->forward(input);
    ASSERT_EQ(out.log_assignment.sizes(), (std::vector<int64_t>{1, 13, 16}));
    EXPECT_TRUE(torch::isfinite(out.log_assignment).all().item<bool>());
    if (!config.visibility_decoder) {
      EXPECT_TRUE((out.visibility0 == 0).all().item<bool>());
    } else {
      EXPECT_TRUE(((out.visibility0 > 0) & (out.visibility0 < 1)).all().item<bool>());
    }
    const std::string path = (testing::ScratchDir("model_variants") / (v.name + ".safetensors")).string();
    SaveSceneGlueModel(model, path, DType::kF32);
    SceneGlueModel loaded = LoadSceneGlueModel(path);
    EXPECT_EQ(loaded->Config().ToJson(), config.ToJson());
    const MatchOutput again = loaded->forward(input);
    EXPECT_TRUE(torch::allclose(again.log_assignment, out.log_assignment, 1e-5, 1e-5));
    EXPECT_TRUE(torch::equal(again.matches0, out.matches0));
  }
  // The official config carries none of the extension keys.
  EXPECT_EQ(SceneGlueConfig{}.ToJson().find("\"attention\""), std::string::npos);
  EXPECT_EQ(SceneGlueConfig{}.ToJson().find("visibility_decoder"), std::string::npos);
}

TEST(ModelConfig, ParsesOfficialKeysAndRejectsUnknownOrBadOnes) {
  const auto config = SceneGlueConfig::FromJson(
      R"({"descriptor_dim": 128, "embed_dim": [128, 128], "depths": [3], "num_heads": [2]})", "cfg");
  EXPECT_EQ(config.Width(), 128);
  EXPECT_EQ(config.NumLayers(), 3);
  EXPECT_EQ(SceneGlueConfig::FromJson(config.ToJson(), "roundtrip").ToJson(), config.ToJson());
  auto expect_error = [](const std::string& json, const std::string& fragment) {
    try {
      SceneGlueConfig::FromJson(json, "weights.safetensors");
      ADD_FAILURE() << "accepted " << json;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("weights.safetensors"), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"descriptor_dim": 256, "layers": 9})", "unknown model config key 'layers'");
  expect_error(R"({"descriptor_dim": "wide"})", "descriptor_dim");
  expect_error(R"({"descriptor_dim": 100, "embed_dim": [100, 100], "num_heads": [3]})", "divisible");
  expect_error(R"({"match_threshold": 1.5})", "match_threshold");
  expect_error(R"({"num_group_tokens": [3, 0]})", "num_group_tokens");
  expect_error(R"([1, 2])", "not a JSON object");
  expect_error(R"({"attention": "sideways"})", "attention must be 'parallel' or 'serial'");
  expect_error(R"({"position_encoder": "sine"})", "position_encoder must be 'wave' or 'mlp'");
  expect_error(R"({"visibility_decoder": 1})", "visibility_decoder");
}

TEST(ModelInputs, ZeroKeypointsGiveEmptyMatchesAndBadInputsAreNamed) {
  SceneGlueModel model(SmallConfig(1));
  model->eval();
  torch::NoGradGuard no_grad;
  MatchInput input;
  input.keypoints0 = torch::zeros({1, 0, 2});
  input.scores0 = torch::zeros({1, 0});
  input.descriptors0 = torch::zeros({1, 64, 0});
  input.keypoints1 = torch::rand({1, 5, 2}) * 50;
  input.scores1 = torch::rand({1, 5});
  input.descriptors1 = torch::randn({1, 64, 5});
  input.height0 = input.width0 = input.height1 = input.width1 = 64;
  MatchOutput out = model->forward(input);
  EXPECT_EQ(out.matches0.sizes(), (std::vector<int64_t>{1, 0}));
  EXPECT_TRUE((out.matches1 == -1).all().item<bool>());
  EXPECT_EQ(out.matches1.size(1), 5);

  // Both images present: the forward runs and returns well-shaped outputs.
  input.keypoints0 = torch::rand({1, 7, 2}) * 50;
  input.scores0 = torch::rand({1, 7});
  input.descriptors0 = torch::randn({1, 64, 7});
  out = model->forward(input);
  EXPECT_EQ(out.log_assignment.sizes(), (std::vector<int64_t>{1, 8, 6}));
  EXPECT_EQ(out.visibility0.sizes(), (std::vector<int64_t>{1, 7}));

  auto expect_error = [&](MatchInput bad, const std::string& fragment) {
    try {
      model->forward(bad);
      ADD_FAILURE() << "accepted input expected to fail with " << fragment;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  MatchInput wrong_dim = input;
  wrong_dim.descriptors1 = torch::randn({1, 32, 5});
  expect_error(wrong_dim, "descriptors1' has 32 channels but the model expects descriptor_dim 64");
  MatchInput nan = input;
  nan.scores0 = input.scores0.clone();
  nan.scores0[0][3] = std::nan("");
  expect_error(nan, "scores0' contains NaN");
  MatchInput outside = input;
  outside.keypoints1 = input.keypoints1.clone();
  outside.keypoints1[0][2][0] = 500.0;
  expect_error(outside, "keypoints1' has keypoints outside the 64x64 image");
  MatchInput shape = input;
  shape.scores1 = torch::rand({1, 4});
  expect_error(shape, "scores1' must be [1 x 5]");
}

// After the baseline initialisation the network's assignment is exactly
// log-domain optimal transport on the descriptor similarities (S / T with the
// dustbin at similarity d), for the official variant and every ablation.
TEST(BaselineInit, UntrainedNetworkEqualsOptimalTransportOnDescriptorSimilarities) {
  struct Variant {
    const char* name;
    std::function<void(SceneGlueConfig&)> apply;
  };
  const std::vector<Variant> variants = {
      {"official", [](SceneGlueConfig&) {}},
      {"serial", [](SceneGlueConfig& c) { c.attention = "serial"; }},
      {"mlp", [](SceneGlueConfig& c) { c.position_encoder = "mlp"; }},
      {"width 96 (input_proj)",
       [](SceneGlueConfig& c) {
         c.embed_dim = {96, 96};
       }},
  };
  const BaselineInitOptions baseline{0.02, 0.85};
  for (const Variant& v : variants) {
    SceneGlueConfig config = SmallConfig(2);
    config.sinkhorn_iterations = 20;
    v.apply(config);
    torch::manual_seed(3);
    SceneGlueModel model(config);
    EXPECT_GT(InitializeAsDescriptorBaseline(*model, baseline), 4) << v.name;
    model->eval();
    MatchInput input;
    const int64_t m = 40, n = 30;
    input.keypoints0 = torch::rand({1, m, 2}) * 100;
    input.keypoints1 = torch::rand({1, n, 2}) * 100;
    input.scores0 = torch::rand({1, m});
    input.scores1 = torch::rand({1, n});
    input.descriptors0 = torch::nn::functional::normalize(torch::randn({1, 64, m}),
                                                          torch::nn::functional::NormalizeFuncOptions().dim(1));
    input.descriptors1 = torch::nn::functional::normalize(torch::randn({1, 64, n}),
                                                          torch::nn::functional::NormalizeFuncOptions().dim(1));
    input.height0 = input.height1 = input.width0 = input.width1 = 101;
    torch::NoGradGuard no_grad;
    const MatchOutput out = model->forward(input);
    const torch::Tensor similarity = torch::einsum("bdm,bdn->bmn", {input.descriptors0, input.descriptors1});
    const torch::Tensor expected = LogOptimalTransport(
        similarity / baseline.temperature, torch::tensor(baseline.dustbin_similarity / baseline.temperature), 20);
    EXPECT_LT((out.log_assignment - expected).abs().max().item<double>(), 1e-3) << v.name;
  }
  EXPECT_THROW(BaselineInitOptions({0.0, 0.85}).Check(), Error);
}

}  // namespace
}  // namespace sceneglue
