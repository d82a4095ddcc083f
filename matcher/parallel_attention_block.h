// One parallel self/cross attention block (official `AttnBlock_ln`).
//
// q/k/v projections and the single `merge` projection are shared by both
// images and by self and cross attention; ONE cross similarity q0·k1ᵀ serves
// both directions (row softmax for image 0, column softmax for image 1). The
// block's MLP fuses [state, self message, cross message] into a residual.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "matcher/attention_block.h"
#include "matcher/torch_utils.h"

namespace sceneglue {

class ParallelAttentionBlockImpl : public AttentionBlock {
 public:
  ParallelAttentionBlockImpl(int64_t channels, int64_t num_heads, int64_t mlp_ratio);

  // x0 [B x C x N0], x1 [B x C x N1] -> updated (x0, x1), same shapes.
  // Records block{prefix}_query/key/value/self_msg/cross_msg/mlp_delta{0,1}.
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x0, const torch::Tensor& x1,
                                                  const Recorder& recorder = {},
                                                  const std::string& prefix = "") override;

 private:
  // Training, recording and the reference engine: libtorch ops (the graph
  // autograd needs), tiled fused attention where it applies.
  std::pair<torch::Tensor, torch::Tensor> ForwardWithOps(const torch::Tensor& x0, const torch::Tensor& x1,
                                                         const Recorder& recorder, const std::string& prefix);
  // The fast engine's inference (no autograd, no recording, one pair): the
  // same maps into buffers laid out for the next step (see the .cc).
  std::pair<torch::Tensor, torch::Tensor> ForwardIntoBuffers(const torch::Tensor& x0, const torch::Tensor& x1);
  bool UsesBuffers(const torch::Tensor& x0, const torch::Tensor& x1, const Recorder& recorder) const;
  // A map ForwardIntoBuffers computes from parameters and keeps until one
  // of them changes.
  struct MergedMap {
    torch::Tensor weight, bias;
    std::vector<int64_t> version;  // of the parameters it was computed from
  };
  // The MLP's first map with the merge folded in ([2C x 3C], bias [2C]).
  // Returns a copy (tensors are shared): pairs matched in parallel share
  // the model, and the first of them may be computing it.
  MergedMap MergedHiddenMap(const torch::Tensor& order);
  // The q/k/v maps' rows in the buffers' head-major channel order, stacked
  // ([3C x C], bias [3C x 1]): one GEMM for all three; kept as MergedHiddenMap.
  MergedMap QueryKeyValueMap(const torch::Tensor& order);

  int64_t num_heads_;
  double scale_;  // 1/sqrt(C): the official blocks scale by the full width
  torch::nn::Conv1d merge_{nullptr};
  torch::nn::ModuleList proj_{nullptr};  // 0: query, 1: key, 2: value
  torch::nn::Sequential mlp_{nullptr};
  MergedMap merged_map_, qkv_map_;
  std::shared_ptr<std::mutex> merged_map_mutex_ =
      std::make_shared<std::mutex>();  // a pointer: the module stays copyable
};
TORCH_MODULE(ParallelAttentionBlock);

}  // namespace sceneglue
