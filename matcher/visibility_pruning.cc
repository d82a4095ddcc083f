#include "matcher/visibility_pruning.h"

#include <algorithm>
#include <cmath>

#include "matcher/dual_softmax_maxima.h"
#include "matcher/sceneglue_model.h"
#include "util/error.h"

namespace sceneglue {

namespace {

// Ascending indices of the keypoints that stay: visibility [N] float32.
torch::Tensor KeptKeypoints(const torch::Tensor& visibility, const VisibilityPruningOptions& options) {
  const int64_t n = visibility.size(0);
  const auto min_keep =
      std::max<int64_t>(1, static_cast<int64_t>(std::ceil(options.min_keep_fraction * static_cast<double>(n))));
  torch::Tensor keep = (visibility >= options.min_visibility).nonzero().squeeze(1);
  if (keep.size(0) < min_keep) keep = std::get<0>(std::get<1>(visibility.topk(min_keep)).sort());
  return keep;
}

// Matches of kept keypoints ([1 x K] indices into the other image's kept
// set, or -1) as [1 x N] indices into the other image's full set.
torch::Tensor ScatterMatches(const torch::Tensor& kept_matches, const torch::Tensor& keep_self,
                             const torch::Tensor& keep_other, int64_t num_self) {
  torch::Tensor full = torch::full({1, num_self}, -1, kept_matches.options());
  const torch::Tensor kept = kept_matches[0];
  const torch::Tensor mapped = torch::where(kept >= 0, keep_other.index_select(0, kept.clamp_min(0)), kept);
  full.select(0, 0).index_copy_(0, keep_self, mapped);
  return full;
}

// [1 x K] values of kept keypoints written over `base` [1 x N].
torch::Tensor ScatterValues(const torch::Tensor& kept_values, const torch::Tensor& keep, const torch::Tensor& base) {
  torch::Tensor full = base.to(torch::kFloat32).clone();
  full.select(0, 0).index_copy_(0, keep, kept_values[0].to(torch::kFloat32));
  return full;
}

// The visibility decoder on a block's output x [B x C x (N+T)] (keypoints, then the tokens): [B x N].
torch::Tensor DecoderOnIntermediate(VisibilityTransformerImpl& decoder, const torch::Tensor& x, int64_t n,
                                    const std::string& image) {
  return decoder.forward(x.slice(2, n), x.slice(2, 0, n), {}, image);
}

}  // namespace

std::vector<std::string> PruningSignalNames() { return {"visibility", "assignment"}; }

PruningSignal ParsePruningSignal(const std::string& name, const std::string& context) {
  if (name == "visibility") return PruningSignal::kVisibility;
  if (name == "assignment") return PruningSignal::kAssignment;
  SG_THROW(context, ": unknown pruning signal '", name, "' (choices: visibility, assignment)");
}

VisibilityPruningOptions CheckedPruningOptions(double min_visibility, const std::string& signal,
                                               const std::string& context) {
  VisibilityPruningOptions options;
  options.min_visibility = min_visibility;
  options.signal = ParsePruningSignal(signal, context);
  options.Check();
  return options;
}

std::pair<torch::Tensor, torch::Tensor> SceneGlueModelImpl::ProvisionalMatchability(const torch::Tensor& x0,
                                                                                    const torch::Tensor& x1) {
  const int64_t m = x0.size(2);
  const torch::Tensor mdesc = ProjectForMatching(torch::cat({x0, x1}, 2));  // [1 x C x (M+N)] float32
  const double score_norm = std::sqrt(static_cast<double>(config_.Width()));
  torch::Tensor scores =
      torch::bmm((mdesc.slice(2, 0, m) / score_norm).transpose(1, 2), mdesc.slice(2, m))[0];  // [M x N]
  if (scores.is_cpu()) {
    scores = scores.contiguous();
    torch::Tensor signal0 = torch::empty({m}, scores.options()),
                  signal1 = torch::empty({scores.size(1)}, scores.options());
    DualSoftmaxMaxima(scores.data_ptr<float>(), m, scores.size(1), signal0.data_ptr<float>(), signal1.data_ptr<float>(),
                      at::get_num_threads());
    return {signal0, signal1};
  }
  // The libtorch formulation (other devices), which the fused kernel is tested against.
  const torch::Tensor row_lse = scores.logsumexp(1, true);  // [M x 1]
  const torch::Tensor col_lse = scores.logsumexp(0, true);  // [1 x N]
  // log P = 2 S - row_lse - col_lse; each image's maximum, in place over one buffer.
  scores.mul_(2.0).sub_(col_lse);
  const torch::Tensor signal0 = (std::get<0>(scores.max(1, true)) - row_lse).exp().squeeze(1);  // [M]
  scores.add_(col_lse).sub_(row_lse);
  const torch::Tensor signal1 = (std::get<0>(scores.max(0, true)) - col_lse).exp().squeeze(0);  // [N]
  return {signal0, signal1};
}

size_t SceneGlueModelImpl::PruningSplit() const {
  const size_t depth = gnn_->PF->NumBlocks();
  return std::clamp<size_t>(static_cast<size_t>(std::ceil(pruning_.after_depth_fraction * static_cast<double>(depth))),
                            1, depth);
}

SceneGlueModelImpl::UpToSplit SceneGlueModelImpl::ForwardUpToSplit(const torch::Tensor& desc0,
                                                                   const torch::Tensor& desc1,
                                                                   const Recorder& recorder) {
  SceneTokenTransformerImpl& transformer = *gnn_->PF;
  UpToSplit s;
  std::tie(s.x0, s.x1) = transformer.ForwardBlocks(transformer.AppendTokens(desc0), transformer.AppendTokens(desc1), 0,
                                                   PruningSplit(), recorder);
  s.visibility0 = DecoderOnIntermediate(*gnn_->grouping, s.x0, desc0.size(2), "0");
  s.visibility1 = DecoderOnIntermediate(*gnn_->grouping, s.x1, desc1.size(2), "1");
  return s;
}

MatchOutput SceneGlueModelImpl::ForwardWithIntermediateVisibility(const torch::Tensor& desc0,
                                                                  const torch::Tensor& desc1,
                                                                  const Recorder& recorder) {
  SceneTokenTransformerImpl& transformer = *gnn_->PF;
  const int64_t m = desc0.size(2), n = desc1.size(2);
  UpToSplit s = ForwardUpToSplit(desc0, desc1, recorder);
  const auto [x0, x1] = transformer.ForwardBlocks(s.x0, s.x1, PruningSplit(), transformer.NumBlocks(), recorder);
  MatchOutput out = MatchHead(x0.slice(2, 0, m), x1.slice(2, 0, n), x0.slice(2, m), x1.slice(2, n), recorder);
  out.intermediate_visibility0 = s.visibility0.to(torch::kFloat32);
  out.intermediate_visibility1 = s.visibility1.to(torch::kFloat32);
  return out;
}

MatchOutput SceneGlueModelImpl::ForwardPruned(const torch::Tensor& desc0, const torch::Tensor& desc1,
                                              const Recorder& recorder) {
  SG_CHECK(desc0.size(0) == 1 && gnn_->grouping, "visibility pruning: needs batch 1 and the visibility decoder");
  SceneTokenTransformerImpl& transformer = *gnn_->PF;
  const size_t depth = transformer.NumBlocks();
  const size_t split = PruningSplit();
  const int64_t m = desc0.size(2), n = desc1.size(2);
  // The model's own visibility decoder on the intermediate features: [1 x M], [1 x N].
  UpToSplit s = ForwardUpToSplit(desc0, desc1, recorder);
  torch::Tensor x0 = s.x0, x1 = s.x1;
  const torch::Tensor early0 = s.visibility0, early1 = s.visibility1;
  torch::Tensor signal0 = early0[0].to(torch::kFloat32), signal1 = early1[0].to(torch::kFloat32);  // [M], [N]
  if (pruning_.signal == PruningSignal::kAssignment) {
    std::tie(signal0, signal1) = ProvisionalMatchability(x0.slice(2, 0, m), x1.slice(2, 0, n));
  }
  recorder.Record("pruning_signal0", signal0);
  recorder.Record("pruning_signal1", signal1);
  const torch::Tensor keep0 = KeptKeypoints(signal0, pruning_);
  const torch::Tensor keep1 = KeptKeypoints(signal1, pruning_);
  const int64_t m_kept = keep0.size(0), n_kept = keep1.size(0);
  x0 = torch::cat({x0.slice(2, 0, m).index_select(2, keep0), x0.slice(2, m)}, 2);  // [1 x C x (M'+T)]
  x1 = torch::cat({x1.slice(2, 0, n).index_select(2, keep1), x1.slice(2, n)}, 2);
  std::tie(x0, x1) = transformer.ForwardBlocks(x0, x1, split, depth, recorder);

  const MatchOutput kept =
      MatchHead(x0.slice(2, 0, m_kept), x1.slice(2, 0, n_kept), x0.slice(2, m_kept), x1.slice(2, n_kept), recorder);
  MatchOutput out;
  out.matches0 = ScatterMatches(kept.matches0, keep0, keep1, m);
  out.matches1 = ScatterMatches(kept.matches1, keep1, keep0, n);
  out.matching_scores0 = ScatterValues(kept.matching_scores0, keep0, torch::zeros({1, m}));
  out.matching_scores1 = ScatterValues(kept.matching_scores1, keep1, torch::zeros({1, n}));
  // Pruned keypoints keep the intermediate estimate.
  out.visibility0 = ScatterValues(kept.visibility0, keep0, early0);
  out.visibility1 = ScatterValues(kept.visibility1, keep1, early1);
  // out.log_assignment stays undefined: its rows would be the kept keypoints only.
  out.num_pruned0 = m - m_kept;
  out.num_pruned1 = n - n_kept;
  return out;
}

}  // namespace sceneglue
