#include "matcher/sceneglue_model.h"

#include <cmath>

#include "matcher/float32_gemm.h"
#include "matcher/optimal_transport.h"
#include "matcher/serial_attention_block.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Keypoints may sit up to half a pixel outside the pixel-centre grid
// ([-0.5, W-0.5]); allow one more pixel for detectors that refine sub-pixel.
constexpr double kKeypointMarginPx = 1.5;

void CheckTensor(const torch::Tensor& t, const char* name, int64_t dims) {
  SG_CHECK(t.defined(), "match input '", name, "' is missing");
  SG_CHECK(t.dim() == dims, "match input '", name, "' must have ", dims, " dimensions, got ", t.sizes());
  SG_CHECK(t.is_floating_point(), "match input '", name, "' must be floating point, got ", t.scalar_type());
  SG_CHECK(t.numel() == 0 || torch::isfinite(t).all().item<bool>(), "match input '", name,
           "' contains NaN or infinite values");
}

void CheckImage(const torch::Tensor& keypoints, const torch::Tensor& scores, const torch::Tensor& descriptors,
                int64_t height, int64_t width, int64_t descriptor_dim, int index) {
  const std::string k = "keypoints" + std::to_string(index);
  const std::string s = "scores" + std::to_string(index);
  const std::string d = "descriptors" + std::to_string(index);
  CheckTensor(keypoints, k.c_str(), 3);
  CheckTensor(scores, s.c_str(), 2);
  CheckTensor(descriptors, d.c_str(), 3);
  const int64_t b = keypoints.size(0);
  const int64_t n = keypoints.size(1);
  SG_CHECK(keypoints.size(2) == 2, "match input '", k, "' must be [B x N x 2], got ", keypoints.sizes());
  SG_CHECK(scores.size(0) == b && scores.size(1) == n, "match input '", s, "' must be [", b, " x ", n, "] to fit ", k,
           ", got ", scores.sizes());
  SG_CHECK(descriptors.size(0) == b && descriptors.size(2) == n, "match input '", d, "' must be [", b, " x C x ", n,
           "] to fit ", k, ", got ", descriptors.sizes());
  SG_CHECK(descriptors.size(1) == descriptor_dim, "match input '", d, "' has ", descriptors.size(1),
           " channels but the model expects descriptor_dim ", descriptor_dim);
  SG_CHECK(height > 0 && width > 0, "image", index, " size must be positive, got ", height, "x", width, " (H x W)");
  if (n > 0) {
    const torch::Tensor x = keypoints.select(2, 0);
    const torch::Tensor y = keypoints.select(2, 1);
    const double lo = -kKeypointMarginPx;
    SG_CHECK((x >= lo).all().item<bool>() && (x <= width - 1 + kKeypointMarginPx).all().item<bool>() &&
                 (y >= lo).all().item<bool>() && (y <= height - 1 + kKeypointMarginPx).all().item<bool>(),
             "match input '", k, "' has keypoints outside the ", width, "x", height, " image (x range ",
             x.min().item<double>(), "..", x.max().item<double>(), ", y range ", y.min().item<double>(), "..",
             y.max().item<double>(), ")");
  }
}

// kpt3 [B x 3 x N]: rows (x_norm, y_norm, score).
torch::Tensor KeypointsWithScore(const torch::Tensor& keypoints, const torch::Tensor& scores, int64_t height,
                                 int64_t width) {
  return torch::cat({NormalizeKeypoints(keypoints, height, width).transpose(1, 2), scores.unsqueeze(1)}, 1);
}

}  // namespace

void CheckMatchInput(const MatchInput& input, int64_t descriptor_dim) {
  CheckImage(input.keypoints0, input.scores0, input.descriptors0, input.height0, input.width0, descriptor_dim, 0);
  CheckImage(input.keypoints1, input.scores1, input.descriptors1, input.height1, input.width1, descriptor_dim, 1);
  SG_CHECK(input.keypoints0.size(0) == input.keypoints1.size(0),
           "match inputs of image 0 and image 1 have different batch sizes (", input.keypoints0.size(0), " vs ",
           input.keypoints1.size(0), ")");
}

SceneTokenTransformerImpl::SceneTokenTransformerImpl(const SceneGlueConfig& config) {
  group_token_ = register_parameter("group_token", torch::zeros({1, config.Width(), config.NumSceneTokens()}));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < config.NumLayers(); ++i) {
    if (config.attention == "serial") {
      blocks_->push_back(SerialAttentionBlock(config.Width(), config.NumHeads(), config.mlp_ratio));
    } else {
      blocks_->push_back(ParallelAttentionBlock(config.Width(), config.NumHeads(), config.mlp_ratio));
    }
  }
}

std::tuple<torch::Tensor, torch::Tensor, torch::Tensor, torch::Tensor> SceneTokenTransformerImpl::forward(
    const torch::Tensor& desc0, const torch::Tensor& desc1, const Recorder& recorder) {
  torch::Tensor x0, x1;
  std::tie(x0, x1) = ForwardBlocks(AppendTokens(desc0), AppendTokens(desc1), 0, blocks_->size(), recorder);
  const int64_t n0 = x0.size(2) - NumTokens();
  const int64_t n1 = x1.size(2) - NumTokens();
  return {x0.slice(2, 0, n0), x1.slice(2, 0, n1), x0.slice(2, n0), x1.slice(2, n1)};
}

torch::ScalarType ResidualStreamType(torch::ScalarType compute) {
  return torch::GradMode::is_enabled() ? compute : torch::kFloat32;
}

torch::Tensor SceneTokenTransformerImpl::AppendTokens(const torch::Tensor& desc) const {
  const torch::Tensor tokens = group_token_.expand({desc.size(0), -1, -1}).to(desc.dtype());
  return torch::cat({desc, tokens}, 2).to(ResidualStreamType(desc.scalar_type()));
}

std::pair<torch::Tensor, torch::Tensor> SceneTokenTransformerImpl::ForwardBlocks(torch::Tensor x0, torch::Tensor x1,
                                                                                 size_t begin, size_t end,
                                                                                 const Recorder& recorder) {
  SG_CHECK(begin <= end && end <= blocks_->size(), "scene-token transformer: blocks [", begin, ", ", end, ") of ",
           blocks_->size());
  for (size_t i = begin; i < end; ++i) {
    std::tie(x0, x1) = blocks_->ptr<AttentionBlock>(i)->forward(x0, x1, recorder, "block" + std::to_string(i) + "_");
    recorder.Record("gnn_block" + std::to_string(i) + "_desc0", x0);
    recorder.Record("gnn_block" + std::to_string(i) + "_desc1", x1);
  }
  return {x0, x1};
}

SceneGraphImpl::SceneGraphImpl(const SceneGlueConfig& config) {
  PF = register_module("PF", SceneTokenTransformer(config));
  if (config.visibility_decoder) {
    grouping =
        register_module("grouping", VisibilityTransformer(config.Width(), config.NumHeads(), config.NumSceneTokens()));
  }
}

SceneGlueModelImpl::SceneGlueModelImpl(const SceneGlueConfig& config) : config_(config) {
  config_.Check();
  bin_score_ = register_parameter("bin_score", torch::tensor(1.0f));
  if (config.HasInputProjection()) {
    input_proj_ = register_module("input_proj", PointwiseConv(config.descriptor_dim, config.Width()));
  }
  if (config.position_encoder == "mlp") {
    kenc_ = register_module("kenc", KeypointMlpEncoder(config.Width(), config.keypoint_encoder));
  } else {
    wave_kenc_ = register_module("wave_kenc", WavePositionEncoder(config.Width(), config.x_ratio, config.m_ratio));
  }
  gnn_ = register_module("gnn", SceneGraph(config));
  final_proj_ = register_module("final_proj", PointwiseConv(config.Width(), config.Width()));
  SetInferenceEngine(InferenceEngine::kFast);
}

void SceneGlueModelImpl::SetInferenceEngine(InferenceEngine engine) {
  const bool fast = engine == InferenceEngine::kFast;
  sinkhorn_engine_ = fast ? SinkhornEngine::kAuto : SinkhornEngine::kReference;
  if (wave_kenc_) wave_kenc_->SetFoldedInference(fast);
  for (const auto& module : modules(/*include_self=*/false)) {
    if (auto* block = dynamic_cast<AttentionBlock*>(module.get())) {
      block->SetAttentionTileRows(fast ? kAttentionTileRows : 0);
    }
    if (auto* decoder = dynamic_cast<VisibilityTransformerImpl*>(module.get())) {
      decoder->SetAttentionTileRows(fast ? kAttentionTileRows : 0);
    }
  }
}

MatchOutput SceneGlueModelImpl::forward(const MatchInput& input, const Recorder& recorder) {
  CheckMatchInput(input, config_.descriptor_dim);
  const int64_t batch = input.keypoints0.size(0);
  const int64_t m = input.keypoints0.size(1);
  const int64_t n = input.keypoints1.size(1);
  const auto float_options = torch::TensorOptions().dtype(torch::kFloat32);

  if (m == 0 || n == 0) {
    // Nothing to match: every keypoint is unmatched; visibility is unknown (0).
    const auto index_options = torch::TensorOptions().dtype(torch::kInt64);
    MatchOutput empty;
    empty.matches0 = torch::full({batch, m}, -1, index_options);
    empty.matches1 = torch::full({batch, n}, -1, index_options);
    empty.matching_scores0 = empty.visibility0 = torch::zeros({batch, m}, float_options);
    empty.matching_scores1 = empty.visibility1 = torch::zeros({batch, n}, float_options);
    return empty;
  }

  // Keypoint normalisation in float32, then cast to the input stage's dtype.
  const torch::Tensor kpt3_0 = KeypointsWithScore(input.keypoints0.to(torch::kFloat32),
                                                  input.scores0.to(torch::kFloat32), input.height0, input.width0);
  const torch::Tensor kpt3_1 = KeypointsWithScore(input.keypoints1.to(torch::kFloat32),
                                                  input.scores1.to(torch::kFloat32), input.height1, input.width1);
  recorder.Record("kpts_normalized_with_score0", kpt3_0);
  recorder.Record("kpts_normalized_with_score1", kpt3_1);

  // Position encoding of both images in one pass (BatchNorm in eval mode is per token).
  // Each encoder map casts its input to its own dtype (ToInferencePrecision).
  torch::Tensor descriptors =
      torch::cat({input.descriptors0, input.descriptors1}, 2).to(torch::kFloat32);                   // [B x D x (M+N)]
  if (input_proj_) descriptors = input_proj_->forward(descriptors.to(ParameterType(*input_proj_)));  // [B x C x (M+N)]
  const torch::Tensor kpt3 = torch::cat({kpt3_0, kpt3_1}, 2);                                        // [B x 3 x (M+N)]
  torch::Tensor encoded;
  if (kenc_) {
    const torch::ScalarType type = ParameterType(*kenc_);
    encoded = kenc_->forward(descriptors.to(type), kpt3.to(type));
  } else {
    const WavePositionEncoderImpl::Encoding wave = wave_kenc_->forward(descriptors, kpt3);
    encoded = wave.encoded;
    if (recorder.Enabled()) {
      for (const auto& [name, tensor] : {std::pair<std::string, torch::Tensor>{"wave_amplitude", wave.amplitude},
                                         {"wave_theta", wave.phase},
                                         {"wave_pe_desc", wave.encoded}}) {
        recorder.Record(name + "0", tensor.slice(2, 0, m));
        recorder.Record(name + "1", tensor.slice(2, m));
      }
    }
  }
  const torch::Tensor desc0 = encoded.slice(2, 0, m);
  const torch::Tensor desc1 = encoded.slice(2, m);

  if (pruning_.Enabled() && batch == 1 && gnn_->grouping && !torch::GradMode::is_enabled()) {
    return ForwardPruned(desc0, desc1, recorder);
  }
  if (intermediate_visibility_) return ForwardWithIntermediateVisibility(desc0, desc1, recorder);
  auto [gnn0, gnn1, tokens0, tokens1] = gnn_->PF->forward(desc0, desc1, recorder);
  return MatchHead(gnn0, gnn1, tokens0, tokens1, recorder);
}

void SceneGlueModelImpl::SetVisibilityPruning(const VisibilityPruningOptions& options) {
  options.Check();
  pruning_ = options;
}

void SceneGlueModelImpl::ToInferencePrecision(torch::ScalarType type) {
  // Module by module (casting all and then back would round the phase map's
  // weights); the dustbin score, the model's own parameter, stays float32.
  to(torch::kFloat32);
  for (const auto& child : named_children()) {
    if (child.key() != "wave_kenc") child.value()->to(type);
  }
  if (wave_kenc_) wave_kenc_->ToInferencePrecision(type);
}

void SceneGlueModelImpl::SetIntermediateVisibility(bool enabled) {
  SG_CHECK(!enabled || gnn_->grouping, "intermediate visibility: the model has no visibility decoder");
  intermediate_visibility_ = enabled;
}

torch::Tensor SceneGlueModelImpl::ProjectForMatching(const torch::Tensor& stacked) {
  if (torch::GradMode::is_enabled()) {
    return ApplyPointwise(final_proj_, stacked.to(final_proj_->weight.scalar_type())).to(torch::kFloat32);
  }
  const torch::Tensor bias = final_proj_->bias.defined() ? final_proj_->bias.to(torch::kFloat32) : final_proj_->bias;
  if (sinkhorn_engine_ != SinkhornEngine::kReference && stacked.device().is_cpu()) {
    // Fast engine: oneDNN's float32 GEMM on the bias-initialised output.
    const torch::Tensor x = stacked.to(torch::kFloat32).contiguous();                              // [B x C x T]
    const torch::Tensor weight = final_proj_->weight.to(torch::kFloat32).squeeze(2).contiguous();  // [C' x C]
    const int64_t batch = x.size(0), in = x.size(1), tokens = x.size(2), out_channels = weight.size(0);
    SG_CHECK(weight.size(1) == in, "final projection: weight ", weight.sizes(), " does not apply to ", x.sizes());
    torch::Tensor y = bias.defined()
                          ? bias.view({1, out_channels, 1}).expand({batch, out_channels, tokens}).contiguous()
                          : torch::zeros({batch, out_channels, tokens}, x.options());
    for (int64_t b = 0; b < batch; ++b) {
      GemmFloat32(GemmTranspose::kNo, GemmTranspose::kNo, out_channels, tokens, in, 1.0f, weight.data_ptr<float>(), in,
                  x[b].data_ptr<float>(), tokens, 1.0f, y[b].data_ptr<float>(), tokens);
    }
    return y;
  }
  // Under the trainer's autocast (validation) the map still returns bf16.
  return ApplyPointwise(final_proj_->weight.to(torch::kFloat32), bias, stacked.to(torch::kFloat32)).to(torch::kFloat32);
}

MatchOutput SceneGlueModelImpl::MatchHead(const torch::Tensor& gnn0, const torch::Tensor& gnn1,
                                          const torch::Tensor& tokens0, const torch::Tensor& tokens1,
                                          const Recorder& recorder) {
  const int64_t batch = gnn0.size(0), m = gnn0.size(2), n = gnn1.size(2);
  const auto float_options = torch::TensorOptions().dtype(torch::kFloat32);
  recorder.Record("gnn_desc0", gnn0);
  recorder.Record("gnn_desc1", gnn1);
  recorder.Record("group_token_out0", tokens0);
  recorder.Record("group_token_out1", tokens1);

  // Without the decoder the visibility is unknown: 0, as for empty inputs.
  const torch::Tensor visibility0 =
      gnn_->grouping ? gnn_->grouping->forward(tokens0, gnn0, recorder, "0") : torch::zeros({batch, m}, float_options);
  const torch::Tensor visibility1 =
      gnn_->grouping ? gnn_->grouping->forward(tokens1, gnn1, recorder, "1") : torch::zeros({batch, n}, float_options);

  // Final projection of both images at once; at inference in float32 (its
  // rounding moves the assignment scores: on fountain-P11 pairs the bf16 engine's
  // largest score difference to float32 fell from 0.039 to 0.029 with the
  // float32 residual stream, docs/BENCHMARKS.md).
  const torch::Tensor mdesc = ProjectForMatching(torch::cat({gnn0, gnn1}, 2));  // [B x C x (M+N)]
  const torch::Tensor mdesc0 = mdesc.slice(2, 0, m);
  const torch::Tensor mdesc1 = mdesc.slice(2, m);
  recorder.Record("mdesc0", mdesc0);
  recorder.Record("mdesc1", mdesc1);

  const double score_norm = std::sqrt(static_cast<double>(config_.Width()));
  torch::Tensor log_assignment;
  const bool needs_grad = torch::GradMode::is_enabled() && mdesc.requires_grad();
  if (sinkhorn_engine_ != SinkhornEngine::kReference && mdesc.device().is_cpu() && !needs_grad) {
    // Fast engine: the score GEMM writes into the Sinkhorn buffer itself.
    log_assignment = EmptyCouplings(batch, m, n);
    torch::Tensor scores = CouplingScores(log_assignment);  // [B x M x N] view
    const torch::Tensor stacked = mdesc.contiguous();       // [B x C x (M+N)]: image 0's columns, then image 1's
    const int64_t channels = stacked.size(1), tokens = stacked.size(2);
    for (int64_t b = 0; b < batch; ++b) {
      const float* desc = stacked[b].data_ptr<float>();
      GemmFloat32(GemmTranspose::kYes, GemmTranspose::kNo, m, n, channels, static_cast<float>(1.0 / score_norm), desc,
                  tokens, desc + m, tokens, 0.0f, scores[b].data_ptr<float>(), n + 1);
    }
    if (recorder.Enabled()) recorder.Record("raw_scores", scores.clone());
    // A bfloat16 network's scores carry bfloat16 rounding already: its
    // Sinkhorn keeps the kernel in bfloat16 too (half the memory traffic).
    const SinkhornKernelStorage storage = final_proj_->weight.scalar_type() == torch::kBFloat16
                                              ? SinkhornKernelStorage::kBfloat16
                                              : SinkhornKernelStorage::kFloat32;
    LogOptimalTransportInPlace(log_assignment, bin_score_, config_.sinkhorn_iterations, storage);
  } else {
    const torch::Tensor raw_scores = torch::einsum("bdn,bdm->bnm", {mdesc0, mdesc1}) / score_norm;  // [B x M x N]
    recorder.Record("raw_scores", raw_scores);
    log_assignment = LogOptimalTransport(raw_scores, bin_score_, config_.sinkhorn_iterations, sinkhorn_engine_);
  }
  recorder.Record("log_assignment", log_assignment);

  MutualMatches matches = ExtractMutualMatches(log_assignment, config_.match_threshold);
  MatchOutput out;
  out.matches0 = matches.matches0;
  out.matches1 = matches.matches1;
  out.matching_scores0 = matches.matching_scores0;
  out.matching_scores1 = matches.matching_scores1;
  out.visibility0 = visibility0.to(torch::kFloat32);
  out.visibility1 = visibility1.to(torch::kFloat32);
  out.log_assignment = log_assignment;
  return out;
}

}  // namespace sceneglue
