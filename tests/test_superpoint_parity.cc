// Parity of multi-scale SuperPoint with the official code on the
// superpoint_ms fixture: dense scores, NMS, the exact keypoint set, per-scale
// samples, fusion, both align_corners variants and given keypoints.
#include <gtest/gtest.h>

#include <filesystem>

#include "fixture_compare.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/torch_utils.h"
#include "test_paths.h"

namespace sceneglue {
namespace {

// README §6: SuperPoint atol 1e-5 on scores and descriptors; keypoint sets exact.
constexpr double kAbsTol = 1e-5;

class SuperPointParity : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = testing::FixturesDir();
    weights_ = dir / "superpoint_ms_weights.safetensors";
    io_path_ = dir / "superpoint_ms_io.safetensors";
    if (!std::filesystem::exists(weights_) || !std::filesystem::exists(io_path_)) {
      GTEST_SKIP() << "SuperPoint-MS fixtures not found in " << dir;
    }
    io_ = std::make_unique<SafetensorsFile>(SafetensorsFile::Read(io_path_.string()));
  }
  torch::Tensor Ref(const std::string& name) const { return ToTorch(io_->Get(name)); }
  void ExpectClose(const std::string& name, const torch::Tensor& got) const {
    const auto c = testing::CompareTensor(name, got, Ref(name), 0.0, kAbsTol);
    EXPECT_TRUE(c.shape_ok) << name << ": shape " << got.sizes() << " vs " << Ref(name).sizes();
    EXPECT_TRUE(c.passed) << name << ": max |diff| " << c.max_abs_diff;
  }
  std::filesystem::path weights_, io_path_;
  std::unique_ptr<SafetensorsFile> io_;
};

TEST_F(SuperPointParity, DetectionAndFusedDescriptorsMatch) {
  SuperPointMS model = LoadSuperPointModel(weights_.string());
  EXPECT_TRUE(model->Config().align_corners);
  torch::NoGradGuard no_grad;
  for (int i = 0; i < 2; ++i) {
    const std::string k = std::to_string(i);
    SCOPED_TRACE("image" + k);
    std::map<std::string, torch::Tensor> recorded;
    const auto features = model->forward(Ref("image" + k), Recorder(&recorded));
    ASSERT_EQ(features.size(), 1u);
    ExpectClose("dense_scores" + k, recorded.at("dense_scores0"));
    ExpectClose("dense_scores_nms" + k, recorded.at("dense_scores_nms0"));
    // The keypoint set and its order are exact.
    EXPECT_TRUE(torch::equal(features[0].keypoints.unsqueeze(0), Ref("keypoints" + k)));
    ExpectClose("scores" + k, features[0].scores.unsqueeze(0));
    ExpectClose("descriptors" + k, features[0].descriptors.unsqueeze(0));
  }
}

TEST_F(SuperPointParity, PerScaleSamplesAndDenseFeaturesMatch) {
  SuperPointMS model = LoadSuperPointModel(weights_.string());
  torch::NoGradGuard no_grad;
  const auto maps = model->Encode(Ref("image0"));
  ExpectClose("dense_feat_s1_0", maps.feat_s1);
  ExpectClose("dense_feat_s2_0", maps.feat_s2);
  ExpectClose("dense_feat_s4_0", maps.feat_s4);
  ExpectClose("dense_feat_s8_0", maps.descriptors);
  const auto d = model->Describe(maps, 0, Ref("keypoints0")[0]);
  const char* scales[] = {"1", "2", "4", "8"};
  for (int s = 0; s < 4; ++s) {
    ExpectClose(std::string("sampled_s") + scales[s] + "_0", d.sampled[s].unsqueeze(0));
  }
  for (int l = 0; l < 3; ++l) ExpectClose("lin" + std::to_string(l) + "_out0", d.linear[l].unsqueeze(0));

  // Given keypoints, corners included.
  const auto g = model->Describe(maps, 0, Ref("given_keypoints")[0]);
  for (int s = 0; s < 4; ++s) ExpectClose(std::string("given_sampled_s") + scales[s], g.sampled[s].unsqueeze(0));
  for (int l = 0; l < 3; ++l) ExpectClose("given_lin" + std::to_string(l) + "_out", g.linear[l].unsqueeze(0));
  ExpectClose("given_descriptors", g.fused.unsqueeze(0));
}

TEST_F(SuperPointParity, AlignCornersFalseVariantMatches) {
  SuperPointMS reference = LoadSuperPointModel(weights_.string());
  SuperPointConfig config = reference->Config();
  config.align_corners = false;
  SuperPointMS model(config);
  {
    torch::NoGradGuard no_grad;
    auto dst = model->named_parameters();
    for (const auto& item : reference->named_parameters()) dst[item.key()].copy_(item.value());
  }
  model->eval();
  torch::NoGradGuard no_grad;
  const auto features = model->forward(Ref("image0"));
  ExpectClose("descriptors0_align_corners_false", features[0].descriptors.unsqueeze(0));
  const auto maps = model->Encode(Ref("image0"));
  ExpectClose("given_descriptors_align_corners_false",
              model->Describe(maps, 0, Ref("given_keypoints")[0]).fused.unsqueeze(0));
  // And the two variants really differ, so this test can tell them apart.
  EXPECT_GT((features[0].descriptors - ToTorch(io_->Get("descriptors0"))[0]).abs().max().item<double>(), 1e-3);
}

}  // namespace
}  // namespace sceneglue
