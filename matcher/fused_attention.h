// Attention for inference on the CPU, fused per tile of queries: one batched
// GEMM for the similarity tile (libtorch's oneDNN/BLAS GEMM), the softmax in
// place in one pass over it (hand-written kernel: no scaled copy, no separate
// max/exp/normalise tensors), one GEMM for the weighted values, and the
// 1/sum normalisation applied to the output, which is D/M times smaller than
// the tile. The [N x M] similarity never exists whole.
#pragma once

#include <torch/torch.h>

#include <utility>

namespace sceneglue {

// softmax_m(q·k * scale) · v, the same contract as MultiHeadAttention:
// query [B x D x H x N], key [B x D x H x M], value [B x Dv x H x M]
// -> [B x Dv x H x N]. CPU, float32 or bfloat16, no autograd; tile_rows >= 1.
torch::Tensor FusedMultiHeadAttention(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value,
                                      double scale, int64_t tile_rows);

// The two directions of one shared similarity s = q0·k1 * scale in one pass
// over its tiles: (softmax over image 1 of s) · v1 -> [B x Dv x H x N0] and
// (softmax over image 0 of s)ᵀ · v0 -> [B x Dv x H x N1], i.e.
// FusedMultiHeadAttention(q0, k1, v1) and FusedMultiHeadAttention(k1, q0, v0)
// with one similarity GEMM and one exponential instead of two each.
// query0 [B x D x H x N0], key1 [B x D x H x N1], value0 [B x Dv x H x N0],
// value1 [B x Dv x H x N1]; CPU, float32 or bfloat16, no autograd.
std::pair<torch::Tensor, torch::Tensor> FusedBidirectionalAttention(const torch::Tensor& query0,
                                                                    const torch::Tensor& key1,
                                                                    const torch::Tensor& value0,
                                                                    const torch::Tensor& value1, double scale,
                                                                    int64_t tile_rows);

// The same two on head-major tensors, into outputs the caller provides (so
// a block can have them written where its next map reads them):
// q [G x N x D], kt [G x D x M], v [G x M x Dv] contiguous (G = batch x
// heads), out [G x N x Dv] of any strides with contiguous rows.
void FusedAttentionHeadMajorInto(const torch::Tensor& q, const torch::Tensor& kt, const torch::Tensor& v, double scale,
                                 int64_t tile_rows, torch::Tensor out);
// q0 [G x N0 x D], k1t [G x D x N1], v0 [G x N0 x Dv], v1 [G x N1 x Dv];
// out0 [G x N0 x Dv] <- softmax over image 1 · v1, out1 [G x N1 x Dv] <-
// softmax over image 0 · v0.
void FusedBidirectionalAttentionHeadMajorInto(const torch::Tensor& q0, const torch::Tensor& k1t,
                                              const torch::Tensor& v0, const torch::Tensor& v1, double scale,
                                              int64_t tile_rows, torch::Tensor out0, torch::Tensor out1);

// A [C x N] map whose channels are head-major (c = h * D + d; rows
// contiguous, any row stride) as the queries' or values' operand of the
// head-major attention: [H x N x D], contiguous (one transpose per head).
torch::Tensor HeadMajorRowsOfChannels(const torch::Tensor& map, int64_t heads);

// Whether FusedMultiHeadAttention takes these inputs (else the libtorch path).
bool FusedAttentionApplies(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& value);

}  // namespace sceneglue
