// The fast inference engine (fused Sinkhorn, attention tiled over queries)
// against the libtorch reference on inputs larger than one attention tile:
// the same matches on >= 99% of keypoints and assignment scores within 0.02
// (issue #15's gate) in bf16, within 1e-4 in fp32; with gradients on, the
// fast engine falls back to the untiled reference graph.
#include <gtest/gtest.h>

#include <map>

#include <torch/torch.h>

#include <string>
#include <thread>
#include <vector>

#include "matcher/attention_block.h"
#include "matcher/baseline_init.h"
#include "matcher/folded_pointwise_chain.h"
#include "matcher/sceneglue_model.h"

namespace sceneglue {
namespace {

MatchInput RandomInput(int64_t n0, int64_t n1, int64_t dim) {
  MatchInput input;
  input.keypoints0 = torch::rand({1, n0, 2}) * torch::tensor({639.0f, 479.0f});
  input.keypoints1 = torch::rand({1, n1, 2}) * torch::tensor({639.0f, 479.0f});
  input.scores0 = torch::rand({1, n0});
  input.scores1 = torch::rand({1, n1});
  // Image 1 repeats image 0's first descriptors (with noise), so there is something to match.
  const torch::Tensor d0 = torch::randn({1, dim, n0});
  torch::Tensor d1 = torch::randn({1, dim, n1});
  d1.slice(2, 0, std::min(n0, n1))
      .copy_(d0.slice(2, 0, std::min(n0, n1)) + 0.2 * torch::randn({1, dim, std::min(n0, n1)}));
  input.descriptors0 = torch::nn::functional::normalize(d0, torch::nn::functional::NormalizeFuncOptions().dim(1));
  input.descriptors1 = torch::nn::functional::normalize(d1, torch::nn::functional::NormalizeFuncOptions().dim(1));
  input.height0 = input.height1 = 480;
  input.width0 = input.width1 = 640;
  return input;
}

SceneGlueConfig SmallConfig() {
  SceneGlueConfig config;
  config.descriptor_dim = 64;
  config.embed_dim = {64, 64};
  config.depths = {2};
  config.sinkhorn_iterations = 20;
  return config;
}

// The descriptor baseline (so that there are matches) with every parameter
// perturbed (so that attention changes the result).
SceneGlueModel PerturbedBaselineModel(uint64_t seed) {
  torch::manual_seed(seed);
  SceneGlueModel model(SmallConfig());
  InitializeAsDescriptorBaseline(*model, BaselineInitOptions{});
  torch::NoGradGuard no_grad;
  for (auto& parameter : model->parameters()) parameter.add_(0.005 * torch::randn_like(parameter));
  model->eval();
  return model;
}

struct Agreement {
  double same_matches = 0;  // share of keypoints of image 0 with the same match (or both unmatched)
  double max_score_difference = 0;
};

Agreement Compare(const MatchOutput& a, const MatchOutput& b) {
  Agreement agreement;
  agreement.same_matches = (a.matches0 == b.matches0).to(torch::kFloat64).mean().item<double>();
  // The assignment between keypoints (the dustbin row and column hold masses up to N, not scores).
  const int64_t m = a.matches0.size(1), n = a.matches1.size(1);
  const torch::Tensor inner_a = a.log_assignment.slice(1, 0, m).slice(2, 0, n).exp();
  const torch::Tensor inner_b = b.log_assignment.slice(1, 0, m).slice(2, 0, n).exp();
  agreement.max_score_difference = (inner_a - inner_b).abs().max().item<double>();
  return agreement;
}

MatchOutput ForwardWith(SceneGlueModel& model, InferenceEngine engine, const MatchInput& input) {
  torch::NoGradGuard no_grad;
  model->SetInferenceEngine(engine);
  return model->forward(input);
}

// Keypoint counts above kAttentionTileRows (and not multiples of it), so tiles are exercised.
constexpr int64_t kN0 = 1300, kN1 = 1100;

TEST(InferenceEngine, TiledAttentionEqualsWholeAttention) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(10);
  const int64_t d = 16, h = 4;
  for (const auto& [n, m] : std::vector<std::pair<int64_t, int64_t>>{{1000, 700}, {512, 300}, {70, 1200}}) {
    const torch::Tensor q = torch::randn({1, d, h, n}), k = torch::randn({1, d, h, m}), v = torch::randn({1, d, h, m});
    const torch::Tensor whole = MultiHeadAttention(q, k, v, 0.25);
    for (const int64_t tile : {64, 300, 512}) {
      EXPECT_LT((MultiHeadAttention(q, k, v, 0.25, tile) - whole).abs().max().item<double>(), 1e-5)
          << n << " x " << m << ", tile " << tile;
    }
    // Image 1's column softmax of the shared similarity is the row softmax of k·qᵀ.
    const torch::Tensor values0 = torch::randn({1, d, h, n});
    const torch::Tensor similarity = torch::einsum("bdhn,bdhm->bhnm", {q, k}) * 0.25;
    const torch::Tensor columns = torch::einsum("bhnm,bdhn->bdhm", {torch::softmax(similarity, 2), values0});
    EXPECT_LT((MultiHeadAttention(k, q, values0, 0.25, 128) - columns).abs().max().item<double>(), 1e-5);
  }
}

TEST(InferenceEngine, FastEqualsReferenceInFloat32) {
  static_assert(kN0 > 2 * kAttentionTileRows, "the test must span several tiles");
  SceneGlueModel model = PerturbedBaselineModel(11);
  const MatchInput input = RandomInput(kN0, kN1, 64);
  const MatchOutput reference = ForwardWith(model, InferenceEngine::kReference, input);
  const MatchOutput fast = ForwardWith(model, InferenceEngine::kFast, input);
  const Agreement agreement = Compare(fast, reference);
  EXPECT_GT((reference.matches0 >= 0).sum().item<int64_t>(), 500);
  EXPECT_GE(agreement.same_matches, 0.999);
  EXPECT_LT(agreement.max_score_difference, 1e-4);
  EXPECT_LT((fast.visibility0 - reference.visibility0).abs().max().item<double>(), 1e-4);
}

TEST(InferenceEngine, FastEqualsReferenceInBf16) {
  SceneGlueModel model = PerturbedBaselineModel(12);
  const MatchInput input = RandomInput(kN0, kN1, 64);
  const MatchOutput reference_fp32 = ForwardWith(model, InferenceEngine::kReference, input);
  model->to(torch::kBFloat16);
  const MatchOutput reference = ForwardWith(model, InferenceEngine::kReference, input);
  const MatchOutput fast = ForwardWith(model, InferenceEngine::kFast, input);
  const Agreement agreement = Compare(fast, reference);
  EXPECT_GE(agreement.same_matches, 0.99);
  EXPECT_LT(agreement.max_score_difference, 0.02);
  // The engine moves scores by less than bf16 itself does (measured here: bf16 vs fp32 ~0.03 at the worst entry).
  EXPECT_LE(agreement.max_score_difference, Compare(reference, reference_fp32).max_score_difference + 1e-3);
  EXPECT_GE(Compare(fast, reference_fp32).same_matches, 0.99);
}

// The fast engine folds each block's merge map into its MLP's first map and
// keeps the product, and keeps the q/k/v maps stacked in its channel order:
// an in-place change of those parameters (an optimiser step, a weights edit)
// must reach the next forward.
TEST(InferenceEngine, FastFollowsAnInPlaceParameterChange) {
  SceneGlueModel model = PerturbedBaselineModel(13);
  const MatchInput input = RandomInput(kN0, kN1, 64);
  (void)ForwardWith(model, InferenceEngine::kFast, input);  // computes and keeps the folded maps
  {
    torch::NoGradGuard no_grad;
    int changed = 0;
    for (auto& item : model->named_parameters()) {
      if (item.key().find(".merge.") != std::string::npos || item.key().find(".mlp.0.") != std::string::npos ||
          item.key().find(".proj.") != std::string::npos) {
        item.value().add_(0.05 * torch::randn_like(item.value()));
        ++changed;
      }
    }
    ASSERT_GE(changed, 10) << "no merge / MLP / q/k/v parameters found by name";
  }
  const MatchOutput reference = ForwardWith(model, InferenceEngine::kReference, input);
  const MatchOutput fast = ForwardWith(model, InferenceEngine::kFast, input);
  const Agreement agreement = Compare(fast, reference);
  EXPECT_GE(agreement.same_matches, 0.999);
  EXPECT_LT(agreement.max_score_difference, 1e-4);
}

// Pairs matched in parallel share one model: two first forwards at once
// (both computing the folded maps) give the serial forward's result.
TEST(InferenceEngine, ConcurrentFirstForwardsOfOneModelAgree) {
  const MatchInput input = RandomInput(700, 600, 64);
  // Every forward on one intra-op thread: the GEMMs' sums then run in the same order.
  auto forward_on_one_thread = [&](SceneGlueModel& model, MatchOutput& out) {
    torch::NoGradGuard no_grad;
    at::set_num_threads(1);
    out = model->forward(input);
  };
  SceneGlueModel serial_model = PerturbedBaselineModel(14);
  serial_model->SetInferenceEngine(InferenceEngine::kFast);
  MatchOutput serial;
  std::thread([&] { forward_on_one_thread(serial_model, serial); }).join();
  SceneGlueModel model = PerturbedBaselineModel(14);
  model->SetInferenceEngine(InferenceEngine::kFast);
  std::vector<MatchOutput> outputs(2);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < outputs.size(); ++t) {
    threads.emplace_back([&, t] { forward_on_one_thread(model, outputs[t]); });
  }
  for (auto& thread : threads) thread.join();
  for (const MatchOutput& out : outputs) {
    EXPECT_TRUE(torch::equal(out.matches0, serial.matches0));
    EXPECT_LT(Compare(out, serial).max_score_difference, 1e-6);
  }
}

VisibilityPruningOptions PruningAt(double threshold, PruningSignal signal) {
  VisibilityPruningOptions options;
  options.min_visibility = threshold;
  options.signal = signal;
  return options;
}

// Conv -> BatchNorm -> ReLU -> Conv -> BatchNorm -> ReLU with trained-looking
// running statistics, in eval mode.
torch::nn::Sequential ChainWithBatchNorms() {
  torch::nn::Sequential layers(PointwiseConv(6, 24), BatchNormLayer(24), torch::nn::ReLU(), PointwiseConv(24, 10),
                               BatchNormLayer(10), torch::nn::ReLU(), PointwiseConv(10, 5));
  torch::NoGradGuard no_grad;
  for (auto& buffer : layers->named_buffers()) {
    if (buffer.key().find("running_mean") != std::string::npos) buffer.value().normal_(0.0, 0.5);
    if (buffer.key().find("running_var") != std::string::npos) buffer.value().uniform_(0.2, 3.0);
  }
  for (auto& parameter : layers->named_parameters()) {
    if (parameter.key().find(".weight") != std::string::npos && parameter.value().dim() == 1) {
      parameter.value().uniform_(0.5, 2.0);  // BatchNorm gammas
    }
  }
  layers->eval();
  return layers;
}

TEST(FoldedPointwiseChain, EqualsTheLayersAndFollowsABufferChange) {
  torch::manual_seed(40);
  torch::nn::Sequential layers = ChainWithBatchNorms();
  ASSERT_TRUE(FoldedPointwiseChain::CanFold(layers));
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({2, 6, 300});
  FoldedPointwiseChain chain;
  const torch::Tensor reference = layers->forward(x);
  EXPECT_GT((reference > 0).to(torch::kFloat32).mean().item<double>(), 0.05);  // the ReLUs do not zero everything
  EXPECT_LT((chain.Apply(layers, x) - reference).abs().max().item<double>(), 1e-5);
  // An in-place update of a running statistic (what loading weights into the
  // buffers does) must reach the next call.
  for (auto& buffer : layers->named_buffers()) {
    if (buffer.key().find("running_mean") != std::string::npos) buffer.value().add_(0.3);
  }
  const torch::Tensor changed = layers->forward(x);
  ASSERT_GT((changed - reference).abs().max().item<double>(), 1e-2);
  EXPECT_LT((chain.Apply(layers, x) - changed).abs().max().item<double>(), 1e-5);
  // bfloat16 maps: the folded weights are rounded once, as the layers' own.
  layers->to(torch::kBFloat16);
  const torch::Tensor bf16 = chain.Apply(layers, x).to(torch::kFloat32);
  EXPECT_EQ(chain.Apply(layers, x).scalar_type(), torch::kBFloat16);
  EXPECT_LT((bf16 - changed).abs().max().item<double>(), 0.05 * changed.abs().max().item<double>());
}

TEST(FoldedPointwiseChain, RefusesWhatItCannotFold) {
  torch::NoGradGuard no_grad;
  EXPECT_FALSE(FoldedPointwiseChain::CanFold(torch::nn::Sequential(PointwiseConv(4, 4), torch::nn::GELU())));
  EXPECT_FALSE(FoldedPointwiseChain::CanFold(torch::nn::Sequential(BatchNormLayer(4), PointwiseConv(4, 4))));
  EXPECT_FALSE(
      FoldedPointwiseChain::CanFold(torch::nn::Sequential(torch::nn::Conv1d(torch::nn::Conv1dOptions(4, 4, 3)))));
  torch::nn::Sequential layers = ChainWithBatchNorms();
  FoldedPointwiseChain chain;
  layers->train();  // batch statistics: nothing to fold
  EXPECT_THROW(chain.Apply(layers, torch::randn({1, 6, 8})), std::exception);
  layers->eval();
  EXPECT_THROW(chain.Apply(layers, torch::randn({1, 5, 8})), std::exception);  // 5 channels into a map of 6
}

TEST(VisibilityPruning, TinyThresholdPrunesNothing) {
  SceneGlueModel model = PerturbedBaselineModel(14);
  const MatchInput input = RandomInput(600, 500, 64);
  const MatchOutput dense = ForwardWith(model, InferenceEngine::kFast, input);
  model->SetVisibilityPruning(PruningAt(1e-9, PruningSignal::kVisibility));
  const MatchOutput pruned = ForwardWith(model, InferenceEngine::kFast, input);
  EXPECT_TRUE(torch::equal(pruned.matches0, dense.matches0));
  EXPECT_TRUE(torch::equal(pruned.matches1, dense.matches1));
  EXPECT_LT((pruned.matching_scores0 - dense.matching_scores0).abs().max().item<double>(), 1e-5);
  EXPECT_LT((pruned.visibility0 - dense.visibility0).abs().max().item<double>(), 1e-5);
  EXPECT_FALSE(pruned.log_assignment.defined()) << "the pruned path returns no full assignment";
  EXPECT_EQ(pruned.num_pruned0, 0);
  EXPECT_EQ(pruned.num_pruned1, 0);
  EXPECT_EQ(dense.num_pruned0, 0);
}

TEST(VisibilityPruning, PrunedKeypointsComeBackUnmatchedAndMatchesStayMutual) {
  SceneGlueModel model = PerturbedBaselineModel(15);
  const int64_t m = 600, n = 500;
  const MatchInput input = RandomInput(m, n, 64);
  const int64_t dense_matched = (ForwardWith(model, InferenceEngine::kFast, input).matches0 >= 0).sum().item<int64_t>();
  VisibilityPruningOptions options = PruningAt(0.999, PruningSignal::kVisibility);  // above every prediction: each
  // image keeps its most visible quarter
  options.min_keep_fraction = 0.25;
  model->SetVisibilityPruning(options);
  const MatchOutput out = ForwardWith(model, InferenceEngine::kFast, input);
  ASSERT_EQ(out.matches0.sizes(), (std::vector<int64_t>{1, m}));
  ASSERT_EQ(out.matches1.sizes(), (std::vector<int64_t>{1, n}));
  // Each image kept ceil(a quarter) of its keypoints; the rest are counted as pruned.
  EXPECT_EQ(out.num_pruned0, m - (m + 3) / 4);
  EXPECT_EQ(out.num_pruned1, n - (n + 3) / 4);
  const auto matches0 = out.matches0[0], matches1 = out.matches1[0];
  const int64_t matched = (matches0 >= 0).sum().item<int64_t>();
  EXPECT_GT(matched, 0);
  EXPECT_LE(matched, n / 4 + 1);  // only kept keypoints of image 1 can be partners
  EXPECT_LT(matched, dense_matched);
  EXPECT_GE(out.matching_scores0.min().item<float>(), 0.0f);
  EXPECT_LE(out.matching_scores0.max().item<float>(), 1.0f);
  // Three quarters of image 0 were pruned: their score is 0 (scattered over zeros).
  EXPECT_GE((out.matching_scores0 == 0).sum().item<int64_t>(), m / 2);
  for (int64_t i = 0; i < m; ++i) {
    const int64_t j = matches0[i].item<int64_t>();
    if (j < 0) continue;
    ASSERT_LT(j, n);
    EXPECT_EQ(matches1[j].item<int64_t>(), i) << "keypoint " << i;
  }
  EXPECT_THROW(model->SetVisibilityPruning(VisibilityPruningOptions{1.5}), std::exception);
  VisibilityPruningOptions bad;
  bad.min_visibility = 0.2;
  bad.after_depth_fraction = 1.0;
  EXPECT_THROW(model->SetVisibilityPruning(bad), std::exception);
}

// The intermediate visibility returned for training is the estimate pruning
// decides on: pruning at its median drops exactly the keypoints below it; the
// dense result does not change when it is requested.
TEST(VisibilityPruning, IntermediateVisibilityIsWhatPruningDecidesOn) {
  SceneGlueModel model = PerturbedBaselineModel(16);
  const MatchInput input = RandomInput(400, 300, 64);
  const MatchOutput plain = ForwardWith(model, InferenceEngine::kFast, input);
  EXPECT_FALSE(plain.intermediate_visibility0.defined());
  model->SetIntermediateVisibility(true);
  const MatchOutput with = ForwardWith(model, InferenceEngine::kFast, input);
  EXPECT_TRUE(torch::equal(with.matches0, plain.matches0));
  EXPECT_LT((with.visibility0 - plain.visibility0).abs().max().item<double>(), 1e-6);
  ASSERT_TRUE(with.intermediate_visibility0.defined());
  ASSERT_EQ(with.intermediate_visibility0.sizes(), (std::vector<int64_t>{1, 400}));
  ASSERT_EQ(with.intermediate_visibility1.sizes(), (std::vector<int64_t>{1, 300}));
  const double threshold = with.intermediate_visibility0.median().item<double>();
  const int64_t below0 = (with.intermediate_visibility0 < threshold).sum().item<int64_t>();
  const int64_t below1 = (with.intermediate_visibility1 < threshold).sum().item<int64_t>();
  ASSERT_GT(below0, 100) << "the estimate varies over keypoints";
  ASSERT_LT(below1, 300 - 75) << "more than the kept quarter stays";
  model->SetIntermediateVisibility(false);
  model->SetVisibilityPruning(PruningAt(threshold, PruningSignal::kVisibility));
  const MatchOutput pruned = ForwardWith(model, InferenceEngine::kFast, input);
  EXPECT_EQ(pruned.num_pruned0, below0);
  EXPECT_EQ(pruned.num_pruned1, below1);
}

// The assignment signal keeps the keypoints that have a partner in the other
// image and prunes those that have none: image 1 holds noisy copies of image
// 0's first half and random descriptors; the copies keep their dense matches.
TEST(VisibilityPruning, AssignmentSignalKeepsKeypointsWithAPartner) {
  SceneGlueModel model = PerturbedBaselineModel(17);
  const int64_t n = 400, half = n / 2;
  MatchInput input = RandomInput(n, n, 64);
  torch::manual_seed(18);
  input.descriptors1.slice(2, half).copy_(torch::nn::functional::normalize(
      torch::randn({1, 64, n - half}), torch::nn::functional::NormalizeFuncOptions().dim(1)));
  const MatchOutput dense = ForwardWith(model, InferenceEngine::kFast, input);
  std::map<std::string, torch::Tensor> recorded;
  model->SetVisibilityPruning(PruningAt(0.5, PruningSignal::kAssignment));
  torch::NoGradGuard no_grad;
  const MatchOutput pruned = model->forward(input, Recorder(&recorded));
  const torch::Tensor signal0 = recorded.at("pruning_signal0"), signal1 = recorded.at("pruning_signal1");
  ASSERT_EQ(signal0.sizes(), (std::vector<int64_t>{n}));
  EXPECT_GT(signal0.slice(0, 0, half).min().item<double>(), 0.5) << "every copied keypoint has its partner";
  EXPECT_GT(signal1.slice(0, 0, half).min().item<double>(), 0.5);
  EXPECT_LE(signal0.max().item<double>(), 1.0);
  // Most keypoints without a partner leave (a few random pairs agree by chance).
  EXPECT_GE(pruned.num_pruned0, half * 8 / 10);
  EXPECT_GE(pruned.num_pruned1, half * 8 / 10);
  EXPECT_LE(pruned.num_pruned0, half);
  const torch::Tensor copies0 = pruned.matches0[0].slice(0, 0, half);
  EXPECT_TRUE(torch::equal(copies0, dense.matches0[0].slice(0, 0, half)));
  EXPECT_GT((copies0 == torch::arange(half)).sum().item<int64_t>(), half * 9 / 10) << "copies match their originals";
  for (int64_t i = 0; i < n; ++i) {  // matches stay mutual across the scatter back to all keypoints
    const int64_t j = pruned.matches0[0][i].item<int64_t>();
    if (j >= 0) {
      EXPECT_EQ(pruned.matches1[0][j].item<int64_t>(), i) << "keypoint " << i;
    }
  }
  EXPECT_THROW(ParsePruningSignal("matchability", "test"), std::exception);
}

TEST(InferenceEngine, GradientsRunTheReferenceGraph) {
  SceneGlueModel model = PerturbedBaselineModel(13);
  model->train();
  const MatchInput input = RandomInput(kN0, 700, 64);
  const MatchOutput with_grad = model->forward(input);  // default engine kFast, but autograd records
  ASSERT_TRUE(with_grad.log_assignment.requires_grad());
  with_grad.log_assignment.slice(1, 0, kN0).slice(2, 0, 700).exp().sum().backward();
  EXPECT_TRUE(model->named_parameters()["bin_score"].grad().defined());
  torch::NoGradGuard no_grad;
  model->SetInferenceEngine(InferenceEngine::kReference);
  // Inference runs the 1x1 maps as GEMMs, training as convolutions: summation order only.
  EXPECT_LT((model->forward(input).log_assignment - with_grad.log_assignment.detach()).abs().max().item<double>(),
            1e-4);
}

}  // namespace
}  // namespace sceneglue
