// Parity of the SceneGlue network with the official implementation, on every
// fixture pair <cfg>_weights.safetensors + <cfg>_io.safetensors found in
// $SCENEGLUE_FIXTURES (default ../shared/fixtures/sceneglue_reference). Works
// for any depth / width / heads stored in the weights' metadata.
#include <gtest/gtest.h>

#include <filesystem>

#include "fixture_compare.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/state_dict_io.h"
#include "matcher/torch_utils.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// Relative tolerance (of each tensor's max |value|). The fixture README (§6)
// measures float32-vs-float64 deviations of at most 1.1e-6 (small) and 1e-5
// (default, decoder_attn_msg) relative to each tensor's maximum; a port with a
// different op order sits at that level, so 2e-5 leaves room for op-order
// differences while a single perturbed weight (see the negative test) moves
// outputs by orders of magnitude more.
constexpr double kRelTol = 2e-5;
constexpr double kAbsTol = 1e-6;

struct FixtureSet {
  std::string name;
  fs::path weights, io;
};

std::vector<FixtureSet> DiscoverMatcherFixtures() {
  std::vector<FixtureSet> sets;
  const fs::path dir = testing::FixturesDir();
  if (!fs::is_directory(dir)) return sets;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    const std::string suffix = "_weights.safetensors";
    if (file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string cfg = file.substr(0, file.size() - suffix.size());
    const fs::path io = dir / (cfg + "_io.safetensors");
    if (!fs::exists(io)) continue;
    // Matcher fixtures hold keypoint inputs; SuperPoint fixtures hold images.
    const SafetensorsFile io_file = SafetensorsFile::Read(io.string());
    if (io_file.Has("image0") || !io_file.Has("descriptors0")) continue;
    sets.push_back({cfg, entry.path(), io});
  }
  std::sort(sets.begin(), sets.end(), [](auto& a, auto& b) { return a.name < b.name; });
  return sets;
}

// Runs the model and compares every tensor the fixture stores that the port
// records or returns. Returns one comparison per compared tensor.
std::vector<testing::TensorComparison> RunParity(SceneGlueModel& model, const SafetensorsFile& io) {
  std::map<std::string, torch::Tensor> recorded;
  torch::NoGradGuard no_grad;
  const MatchOutput out = model->forward(testing::InputFromFixture(io), Recorder(&recorded));
  recorded["matches0"] = out.matches0;
  recorded["matches1"] = out.matches1;
  recorded["matching_scores0"] = out.matching_scores0;
  recorded["matching_scores1"] = out.matching_scores1;
  recorded["official_conf_matrix_with_bin"] = out.log_assignment.exp();
  const torch::Tensor valid = out.matches0[0] >= 0;
  recorded["official_mconf"] = out.matching_scores0[0].index({valid});
  recorded["official_mkpts0_f"] = ToTorch(io.Get("keypoints0"))[0].index({valid});
  recorded["official_mkpts1_f"] = ToTorch(io.Get("keypoints1"))[0].index({out.matches0[0].index({valid})});

  std::vector<testing::TensorComparison> results;
  for (const std::string& name : io.Names()) {
    if (name == "planted_matches0" || name == "official_m_bids") continue;
    if (io.Has(name) && recorded.count(name) == 0) {
      const std::string inputs = io.MetadataValue("inputs");
      if (inputs.find(name) != std::string::npos) continue;  // an input, not an output
    }
    const torch::Tensor reference = ToTorch(io.Get(name));
    auto it = recorded.find(name);
    if (it == recorded.end()) {
      testing::TensorComparison missing;
      missing.name = name + " (not produced by the port)";
      missing.passed = false;
      results.push_back(missing);
      continue;
    }
    results.push_back(testing::CompareTensor(name, it->second, reference, kRelTol, kAbsTol));
  }
  return results;
}

class SceneGlueParity : public ::testing::Test {
 protected:
  void SetUp() override {
    sets_ = DiscoverMatcherFixtures();
    if (sets_.empty()) GTEST_SKIP() << "no SceneGlue fixture pairs in " << testing::FixturesDir();
  }
  std::vector<FixtureSet> sets_;
};

TEST_F(SceneGlueParity, EveryIntermediateMatchesTheOfficialCode) {
  for (const FixtureSet& set : sets_) {
    SCOPED_TRACE("fixture " + set.name);
    SceneGlueModel model = LoadSceneGlueModel(set.weights.string());
    const SafetensorsFile io = SafetensorsFile::Read(set.io.string());
    const auto results = RunParity(model, io);
    // Every block's output must be among the compared tensors.
    size_t blocks = 0;
    for (const auto& r : results) blocks += r.name.rfind("gnn_block", 0) == 0;
    EXPECT_EQ(blocks, 2u * model->Config().NumLayers());
    EXPECT_GE(results.size(), 40u);
    double worst_relative = 0.0;
    for (const auto& r : results) {
      EXPECT_TRUE(r.shape_ok) << r.name << ": shape differs";
      EXPECT_TRUE(r.passed) << r.name << ": max |diff| " << r.max_abs_diff << " > tolerance " << r.tolerance;
      if (r.max_abs_reference > 0) worst_relative = std::max(worst_relative, r.max_abs_diff / r.max_abs_reference);
    }
    std::cout << "[parity] " << set.name << ": " << results.size() << " tensors compared, worst relative deviation "
              << worst_relative << "\n";
  }
}

TEST_F(SceneGlueParity, PerturbedWeightFailsParity) {
  // Proves the comparison can fail: one attention key weight moved by 1e-3.
  const FixtureSet& set = sets_.front();
  SceneGlueModel model = LoadSceneGlueModel(set.weights.string());
  {
    torch::NoGradGuard no_grad;
    for (auto& item : model->named_parameters()) {
      if (item.key() == "gnn.PF.blocks.0.proj.1.weight") item.value().view(-1)[0] += 1e-3;
    }
  }
  const auto results = RunParity(model, SafetensorsFile::Read(set.io.string()));
  size_t failed = 0;
  for (const auto& r : results) failed += !r.passed;
  EXPECT_GT(failed, 0u) << "a perturbed weight still passed parity: the test cannot fail";
  // Everything upstream of block 0's keys still agrees.
  for (const auto& r : results) {
    if (r.name.rfind("wave_", 0) == 0 || r.name.rfind("kpts_", 0) == 0) {
      EXPECT_TRUE(r.passed) << r.name;
    }
    if (r.name == "block0_key0" || r.name == "block0_key1") {
      EXPECT_FALSE(r.passed) << r.name;
    }
  }
}

TEST_F(SceneGlueParity, StrictLoadingReportsEveryProblemTogether) {
  const FixtureSet& set = sets_.front();
  const SafetensorsFile file = SafetensorsFile::Read(set.weights.string());
  std::vector<std::pair<std::string, SafeTensor>> tensors;
  for (const std::string& name : file.Names()) {
    if (name == "final_proj.bias") continue;  // missing
    SafeTensor t = file.Get(name);
    if (name == "bin_score") t.shape = {1};  // shape mismatch
    tensors.emplace_back(name, t);
  }
  tensors.emplace_back("gnn.extra.weight", file.Get("final_proj.bias"));  // unexpected
  const auto path = testing::ScratchDir("strict_loading") / "broken.safetensors";
  WriteSafetensors(path.string(), tensors, file.Metadata());
  try {
    LoadSceneGlueModel(path.string());
    FAIL() << "broken weights loaded";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("broken.safetensors"), std::string::npos) << message;
    EXPECT_NE(message.find("missing keys [final_proj.bias]"), std::string::npos) << message;
    EXPECT_NE(message.find("unexpected keys [gnn.extra.weight]"), std::string::npos) << message;
    EXPECT_NE(message.find("bin_score (file [1], model [])"), std::string::npos) << message;
  }
}

TEST_F(SceneGlueParity, SavedWeightsReloadBitExactly) {
  const FixtureSet& set = sets_.front();
  SceneGlueModel model = LoadSceneGlueModel(set.weights.string());
  const auto path = testing::ScratchDir("save_reload") / "copy.safetensors";
  SaveSceneGlueModel(model, path.string(), DType::kF32);
  SceneGlueModel reloaded = LoadSceneGlueModel(path.string());
  const auto a = NamedStateTensors(*model), b = NamedStateTensors(*reloaded);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << a[i].first;
  }
}

}  // namespace
}  // namespace sceneglue
