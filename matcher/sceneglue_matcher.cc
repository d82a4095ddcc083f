#include "matcher/sceneglue_matcher.h"

#include <torch/torch.h>

#include "matcher/precision.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/state_dict_io.h"
#include "util/error.h"
#include "util/thread_count.h"

namespace sceneglue {

void SceneGlueMatcherOptions::Check() const {
  SG_CHECK(!weights_path.empty(), "sceneglue matcher: no weights file given (use --weights)");
  ParsePrecision(precision);
  SG_CHECK(match_threshold < 0 || match_threshold <= 1.0, "sceneglue matcher: match_threshold must lie in [0, 1]");
  SG_CHECK(num_threads >= 0, "sceneglue matcher: num_threads must be >= 0");
  ParseInferenceEngine(engine, "sceneglue matcher: engine");
  Pruning();
}

VisibilityPruningOptions SceneGlueMatcherOptions::Pruning() const {
  return CheckedPruningOptions(prune_visibility, prune_signal, "sceneglue matcher: prune_signal");
}

struct SceneGlueMatcher::Impl {
  SceneGlueModel model{nullptr};
  Precision precision = Precision::kFloat32;
  ThreadCountSource threads;
};

SceneGlueMatcher::SceneGlueMatcher(const SceneGlueMatcherOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  // libtorch may default to one intra-op thread: always set the count.
  impl_->threads = ResolveThreadCount(options.num_threads);
  torch::set_num_threads(impl_->threads.threads);
  const SafetensorsFile file = SafetensorsFile::Read(options.weights_path);
  SceneGlueConfig config = ReadSceneGlueConfig(file);
  if (options.match_threshold >= 0) config.match_threshold = options.match_threshold;
  if (options.sinkhorn_iterations >= 0) config.sinkhorn_iterations = options.sinkhorn_iterations;
  impl_->model = SceneGlueModel(config);
  LoadStateDictStrict(*impl_->model, file);
  impl_->model->eval();
  impl_->model->SetInferenceEngine(ParseInferenceEngine(options.engine));
  impl_->model->SetVisibilityPruning(options.Pruning());
  impl_->precision = ResolvePrecision(ParsePrecision(options.precision));
  impl_->model->ToInferencePrecision(ScalarTypeOf(impl_->precision));
}

SceneGlueMatcher::~SceneGlueMatcher() = default;
int SceneGlueMatcher::NumThreads() const { return impl_->threads.threads; }
std::string SceneGlueMatcher::ThreadSource() const { return impl_->threads.source; }
SceneGlueMatcher::SceneGlueMatcher(SceneGlueMatcher&&) noexcept = default;

int SceneGlueMatcher::DescriptorDim() const { return impl_->model->Config().descriptor_dim; }
std::string SceneGlueMatcher::ResolvedPrecision() const { return PrecisionName(impl_->precision); }

namespace {

// [N x 2] keypoints, [N] scores, [N x D] descriptors -> batched network inputs.
void ToNetworkInput(const ImageFeatures& f, torch::Tensor* keypoints, torch::Tensor* scores,
                    torch::Tensor* descriptors) {
  const int64_t n = static_cast<int64_t>(f.Size());
  const int64_t d = f.descriptor_dim;
  *keypoints = torch::from_blob(const_cast<float*>(f.keypoints.data()), {1, n, 2}, torch::kFloat32).clone();
  *scores = torch::from_blob(const_cast<float*>(f.scores.data()), {1, n}, torch::kFloat32).clone();
  *descriptors = torch::from_blob(const_cast<float*>(f.descriptors.data()), {1, n, d}, torch::kFloat32)
                     .transpose(1, 2)
                     .contiguous();  // [1 x D x N]
}

}  // namespace

PairMatches SceneGlueMatcher::Match(const ImageFeatures& features0, const ImageFeatures& features1) const {
  features0.Check("sceneglue matcher image 0");
  features1.Check("sceneglue matcher image 1");
  const int expected = DescriptorDim();
  for (const ImageFeatures* f : {&features0, &features1}) {
    SG_CHECK(f->Size() == 0 || f->descriptor_dim == expected, "sceneglue matcher: the features have ",
             f->descriptor_dim, "-d descriptors but the weights expect descriptor_dim ", expected);
  }
  MatchInput input;
  ToNetworkInput(features0, &input.keypoints0, &input.scores0, &input.descriptors0);
  ToNetworkInput(features1, &input.keypoints1, &input.scores1, &input.descriptors1);
  if (features0.Size() == 0) input.descriptors0 = torch::zeros({1, expected, 0});
  if (features1.Size() == 0) input.descriptors1 = torch::zeros({1, expected, 0});
  input.height0 = features0.height;
  input.width0 = features0.width;
  input.height1 = features1.height;
  input.width1 = features1.width;

  torch::NoGradGuard no_grad;
  // The thread count is per calling thread (OpenMP): a pair matched on a
  // worker thread runs with the matcher's count too.
  if (at::get_num_threads() != impl_->threads.threads) torch::set_num_threads(impl_->threads.threads);
  const MatchOutput out = impl_->model->forward(input);
  PairMatches result;
  const torch::Tensor m0 = out.matches0[0].to(torch::kInt32).contiguous();
  const torch::Tensor s0 = out.matching_scores0[0].contiguous();
  const torch::Tensor v0 = out.visibility0[0].contiguous();
  const torch::Tensor v1 = out.visibility1[0].contiguous();
  result.matches0.assign(m0.data_ptr<int32_t>(), m0.data_ptr<int32_t>() + m0.numel());
  result.scores0.assign(s0.data_ptr<float>(), s0.data_ptr<float>() + s0.numel());
  result.visibility0.assign(v0.data_ptr<float>(), v0.data_ptr<float>() + v0.numel());
  result.visibility1.assign(v1.data_ptr<float>(), v1.data_ptr<float>() + v1.numel());
  result.num_pruned0 = static_cast<size_t>(out.num_pruned0);
  result.num_pruned1 = static_cast<size_t>(out.num_pruned1);
  // Only valid matches carry a score, as in HLoc's matches.h5.
  for (size_t i = 0; i < result.matches0.size(); ++i) {
    if (result.matches0[i] < 0) result.scores0[i] = 0.f;
  }
  return result;
}

namespace {

ModelSummary Summarize(const torch::nn::Module& module, const std::vector<std::string>& groups) {
  ModelSummary summary;
  for (const std::string& group : groups) summary.parameters_per_module.emplace_back(group, 0);
  for (const auto& item : module.named_parameters()) {
    summary.total_parameters += item.value().numel();
    for (auto& [group, count] : summary.parameters_per_module) {
      if (item.key() == group || item.key().rfind(group + ".", 0) == 0) {
        count += item.value().numel();
        break;
      }
    }
  }
  for (const auto& item : module.named_buffers()) summary.buffer_elements += item.value().numel();
  return summary;
}

}  // namespace

ModelSummary SummarizeModelFile(const std::string& path) {
  const SafetensorsFile file = SafetensorsFile::Read(path);
  ModelSummary summary;
  if (file.Has("conv1a.weight")) {
    SuperPointMS model = LoadSuperPointModel(path);
    summary = Summarize(*model, {"conv1a", "conv1b", "conv2a", "conv2b", "conv3a", "conv3b", "conv4a", "conv4b",
                                 "convPa", "convPb", "convDa", "convDb", "lin0", "lin1", "lin2", "merge"});
    summary.kind = "superpoint_ms";
    summary.config_json = model->Config().ToJson();
  } else {
    SceneGlueModel model = LoadSceneGlueModel(file);
    std::vector<std::string> groups = {"wave_kenc", "gnn.PF.group_token"};
    for (int i = 0; i < model->Config().NumLayers(); ++i) groups.push_back("gnn.PF.blocks." + std::to_string(i));
    groups.insert(groups.end(), {"gnn.grouping", "final_proj", "bin_score"});
    summary = Summarize(*model, groups);
    summary.kind = "sceneglue";
    summary.config_json = model->Config().ToJson();
  }
  summary.metadata = file.Metadata();
  summary.metadata.erase("config");
  return summary;
}

}  // namespace sceneglue
