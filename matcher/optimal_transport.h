// Log-space Sinkhorn optimal transport with a learnable dustbin, and the
// mutual-max match extraction that reads matches off its result.
#pragma once

#include <torch/torch.h>

#include "matcher/fused_sinkhorn.h"

namespace sceneglue {

// kReference: libtorch ops (differentiable: training uses it). kFused: the
// in-place kernel of matcher/fused_sinkhorn.h (inference only). kAuto: fused
// when no gradient is needed, the input is on the CPU and both sides are
// non-empty; else the reference.
enum class SinkhornEngine { kAuto, kReference, kFused };

// scores [B x M x N], dustbin_score [] -> log assignment [B x (M+1) x (N+1)],
// with log(M+N) added back (as the official `log_optimal_transport`).
// Computed in float32 whatever the input dtype.
torch::Tensor LogOptimalTransport(const torch::Tensor& scores, const torch::Tensor& dustbin_score, int64_t iterations,
                                  SinkhornEngine engine = SinkhornEngine::kAuto);

// The fused engine without a separate score tensor (at 4,096 keypoints it is
// 67 MB): the caller writes the [B x M x N] scores straight into the
// `CouplingScores` view of an `EmptyCouplings` buffer (a GEMM can write there
// directly), then `LogOptimalTransportInPlace` fills the dustbins and turns
// the buffer into the log assignment of LogOptimalTransport. CPU, no autograd.
torch::Tensor EmptyCouplings(int64_t batch, int64_t m, int64_t n);  // [B x (M+1) x (N+1)] float32
torch::Tensor CouplingScores(const torch::Tensor& couplings);       // its [B x M x N] view
// `kernel_storage`: see SinkhornKernelStorage (the bfloat16 engine's choice).
void LogOptimalTransportInPlace(torch::Tensor& couplings, const torch::Tensor& dustbin_score, int64_t iterations,
                                SinkhornKernelStorage kernel_storage = SinkhornKernelStorage::kFloat32);

struct MutualMatches {
  torch::Tensor matches0;          // [B x M] int64, index into image 1 or -1
  torch::Tensor matches1;          // [B x N] int64, index into image 0 or -1
  torch::Tensor matching_scores0;  // [B x M] exp(row max) where mutual, else 0
  torch::Tensor matching_scores1;  // [B x N]
};

// Mutual row/column argmax over the assignment without dustbins; a match is
// valid when mutual and its score is strictly above `threshold`.
MutualMatches ExtractMutualMatches(const torch::Tensor& log_assignment, double threshold);

}  // namespace sceneglue
