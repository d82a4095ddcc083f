// Torch-free entry points for benchmarks: each returns a callable that runs
// one timed unit of work on inputs prepared up front.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "matcher/model_config.h"

namespace sceneglue {

// One SceneGlue forward (no grad) of `config` with random weights on random
// keypoints: `num_keypoints` per image, images of 640x480. `fast_engine`:
// InferenceEngine::kFast (fused attention and Sinkhorn), else kReference.
std::function<void()> MakeSceneGlueForwardRunner(const SceneGlueConfig& config, int num_keypoints,
                                                 const std::string& precision, uint64_t seed, bool fast_engine = false);

// Log-space Sinkhorn alone on a random [1 x N x N] score matrix (float32).
std::function<void()> MakeSinkhornRunner(int num_keypoints, int iterations, uint64_t seed, bool fused_sinkhorn = false);

// One multi-head attention, query/key/value [1 x D x H x N] random in
// `precision`, heads x dim = channels, over tiles of `tile_rows` queries
// (0: untiled): `fused` FusedMultiHeadAttention, else libtorch ops.
std::function<void()> MakeAttentionRunner(int num_keypoints, int channels, int heads, const std::string& precision,
                                          int tile_rows, bool fused, uint64_t seed);

// Both directions of one cross attention (q0, k1, v0, v1 random as above):
// `shared` FusedBidirectionalAttention (one similarity), else two
// FusedMultiHeadAttention calls (the similarity computed twice).
std::function<void()> MakeCrossAttentionRunner(int num_keypoints, int channels, int heads, const std::string& precision,
                                               int tile_rows, bool shared, uint64_t seed);

// The GEMM rate of this machine through libtorch: an n x n x n matmul in
// `precision` (fp32 | bf16), median of `repeats` after a warm-up, GFLOP/s.
double MeasureGemmGflops(int n, const std::string& precision, int repeats);

// The rate of the attention's own GEMM shapes: `batch` products of [m x k] and
// [k x n] (bmm), median of `repeats`, GFLOP/s. At head dimension 64 the
// similarity is k = 64 and the weighted values n = 64 (issue #30's bound).
double MeasureBatchedGemmGflops(int batch, int m, int k, int n, const std::string& precision, int repeats);

}  // namespace sceneglue
