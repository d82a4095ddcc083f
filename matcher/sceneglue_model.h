// The SceneGlue matcher network; module and parameter names equal the
// official state_dict keys (`wave_kenc.*`, `gnn.PF.*`, `gnn.grouping.*`,
// `final_proj.*`, `bin_score`), so converted official checkpoints load as is.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

#include "matcher/inference_engine.h"
#include "matcher/keypoint_mlp_encoder.h"
#include "matcher/model_config.h"
#include "matcher/optimal_transport.h"
#include "matcher/parallel_attention_block.h"
#include "matcher/torch_utils.h"
#include "matcher/visibility_pruning.h"
#include "matcher/visibility_transformer.h"
#include "matcher/wave_position_encoder.h"

namespace sceneglue {

// One image pair (or a batch of B pairs with equal keypoint counts).
struct MatchInput {
  torch::Tensor keypoints0;         // [B x M x 2] pixel (x, y), pixel centres at integers
  torch::Tensor keypoints1;         // [B x N x 2]
  torch::Tensor scores0;            // [B x M] detection scores
  torch::Tensor scores1;            // [B x N]
  torch::Tensor descriptors0;       // [B x C x M]
  torch::Tensor descriptors1;       // [B x C x N]
  int64_t height0 = 0, width0 = 0;  // image sizes the keypoints live in
  int64_t height1 = 0, width1 = 0;
};

struct MatchOutput {
  torch::Tensor matches0;          // [B x M] int64, -1 = unmatched
  torch::Tensor matches1;          // [B x N] int64
  torch::Tensor matching_scores0;  // [B x M] float32
  torch::Tensor matching_scores1;  // [B x N] float32
  torch::Tensor visibility0;       // [B x M] float32 probability of being visible in the other view
  torch::Tensor visibility1;       // [B x N] float32
  torch::Tensor log_assignment;    // [B x (M+1) x (N+1)] float32 (undefined when M or N is 0)
  // Visibility pruning (batch 1): keypoints of each image that left after the first blocks; 0 when dense.
  int64_t num_pruned0 = 0;
  int64_t num_pruned1 = 0;
  // The visibility decoder on the features after the pruning split ([B x M] / [B x N] float32), the
  // estimate pruning decides on; defined only with SetIntermediateVisibility(true), for training it.
  torch::Tensor intermediate_visibility0;
  torch::Tensor intermediate_visibility1;
};

// Validates shapes, finiteness and keypoint ranges; errors name the tensor.
void CheckMatchInput(const MatchInput& input, int64_t descriptor_dim);

// The scene-token transformer (official `gnn.PF`): the learned scene tokens
// ride along with each image's keypoints through all blocks.
// The type of the blocks' residual stream x <- x + block(x): the compute type
// when training (autocast), float32 at inference, so that bf16 inference rounds
// each block's update, not the accumulated state (its maps still run in bf16).
torch::ScalarType ResidualStreamType(torch::ScalarType compute);

class SceneTokenTransformerImpl : public torch::nn::Module {
 public:
  explicit SceneTokenTransformerImpl(const SceneGlueConfig& config);
  // desc0 [B x C x M], desc1 [B x C x N] -> (desc0', desc1', tokens0 [B x C x T], tokens1).
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor, torch::Tensor> forward(const torch::Tensor& desc0,
                                                                                 const torch::Tensor& desc1,
                                                                                 const Recorder& recorder = {});

  // The pieces of forward, for running the blocks in two parts (pruning):
  // desc [B x C x N] -> [B x C x (N+T)] with the tokens as the last T columns,
  // in ResidualStreamType;
  // blocks [begin, end) on two such tensors.
  torch::Tensor AppendTokens(const torch::Tensor& desc) const;
  std::pair<torch::Tensor, torch::Tensor> ForwardBlocks(torch::Tensor x0, torch::Tensor x1, size_t begin, size_t end,
                                                        const Recorder& recorder = {});
  size_t NumBlocks() const { return blocks_->size(); }
  int64_t NumTokens() const { return group_token_.size(2); }

 private:
  torch::Tensor group_token_;  // [1 x C x T]
  torch::nn::ModuleList blocks_{nullptr};
};
TORCH_MODULE(SceneTokenTransformer);

// Holder of `PF` and `grouping`, named `gnn` as in the official code.
class SceneGraphImpl : public torch::nn::Module {
 public:
  explicit SceneGraphImpl(const SceneGlueConfig& config);
  SceneTokenTransformer PF{nullptr};
  VisibilityTransformer grouping{nullptr};  // absent when config.visibility_decoder is false
};
TORCH_MODULE(SceneGraph);

// Queries per attention tile of the fast engine: at 4,096 keypoints and 4
// heads one bf16 tile of the similarity is 16 MB instead of 128 MB whole.
// 512: the fastest of 256 / 512 / 1,024 for the whole forward, the column GEMM
// of the bidirectional attention (whose depth the tile is) the reason
// (docs/BENCHMARKS.md).
constexpr int64_t kAttentionTileRows = 512;

class SceneGlueModelImpl : public torch::nn::Module {
 public:
  explicit SceneGlueModelImpl(const SceneGlueConfig& config);

  // Runs the network; records the fixture-named intermediates into `recorder`.
  // Computation runs in the parameters' dtype; scores, Sinkhorn and outputs in float32.
  MatchOutput forward(const MatchInput& input, const Recorder& recorder = {});

  const SceneGlueConfig& Config() const { return config_; }
  // How inference runs (not part of the weights). kFast (the default): the
  // fused attention over kAttentionTileRows queries and the fused Sinkhorn
  // with the score GEMM writing into its buffer, only where no gradient is
  // needed; kReference: libtorch ops, untiled, throughout (the parity
  // baseline). Both run LayerNorm in float32 and 1x1 maps as GEMMs at inference.
  void SetInferenceEngine(InferenceEngine engine);
  // Visibility-guided pruning at inference (matcher/visibility_pruning.h):
  // applies without gradients, at batch size 1, with the visibility decoder.
  void SetVisibilityPruning(const VisibilityPruningOptions& options);
  // Also return the decoder's estimate after the pruning split (MatchOutput::
  // intermediate_visibility0/1), so training can supervise what pruning uses.
  // Needs the visibility decoder; the dense result is unchanged.
  void SetIntermediateVisibility(bool enabled);
  // Casts the network to `type` for inference but keeps the wave encoder's
  // phase map (WavePositionEncoderImpl::ToInferencePrecision) and the dustbin
  // score (the Sinkhorn runs in float32) in float32: rounded to bf16 they moved
  // fountain-P11 assignment scores by up to 0.029 (docs/BENCHMARKS.md).
  void ToInferencePrecision(torch::ScalarType type);

 private:
  // Visibility, final projection, Sinkhorn and matches from the transformer's outputs.
  MatchOutput MatchHead(const torch::Tensor& gnn0, const torch::Tensor& gnn1, const torch::Tensor& tokens0,
                        const torch::Tensor& tokens1, const Recorder& recorder);
  // forward with pruning after the first blocks (matcher/visibility_pruning.cc).
  MatchOutput ForwardPruned(const torch::Tensor& desc0, const torch::Tensor& desc1, const Recorder& recorder);
  // Dense forward that also returns the intermediate visibility (same file).
  MatchOutput ForwardWithIntermediateVisibility(const torch::Tensor& desc0, const torch::Tensor& desc1,
                                                const Recorder& recorder);
  // The pruning signal PruningSignal::kAssignment of the keypoint features
  // x0 [1 x C x M], x1 [1 x C x N] after the split: [M], [N] float32 in (0, 1].
  std::pair<torch::Tensor, torch::Tensor> ProvisionalMatchability(const torch::Tensor& x0, const torch::Tensor& x1);
  // final_proj of stacked features [B x C x K] as float32 (at inference the map runs in float32).
  torch::Tensor ProjectForMatching(const torch::Tensor& stacked);
  // The first block after the pruning split.
  size_t PruningSplit() const;
  // The blocks before the split and the decoder on their output, shared by both forwards above.
  struct UpToSplit {
    torch::Tensor x0, x1;                    // [B x C x (M+T)], [B x C x (N+T)]
    torch::Tensor visibility0, visibility1;  // [B x M], [B x N]
  };
  UpToSplit ForwardUpToSplit(const torch::Tensor& desc0, const torch::Tensor& desc1, const Recorder& recorder);

  SceneGlueConfig config_;
  VisibilityPruningOptions pruning_;
  bool intermediate_visibility_ = false;
  SinkhornEngine sinkhorn_engine_ = SinkhornEngine::kAuto;
  torch::Tensor bin_score_;                 // [] dustbin score
  torch::nn::Conv1d input_proj_{nullptr};   // descriptor_dim -> C, only when they differ
  WavePositionEncoder wave_kenc_{nullptr};  // position_encoder "wave" (official)
  KeypointMlpEncoder kenc_{nullptr};        // position_encoder "mlp" (ablation)
  SceneGraph gnn_{nullptr};
  torch::nn::Conv1d final_proj_{nullptr};
};
TORCH_MODULE(SceneGlueModel);

}  // namespace sceneglue
