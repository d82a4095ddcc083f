// Log-domain Sinkhorn for inference, fused: the row and column log-sum-exp
// passes run over the coupling matrix in place, cache-blocked, with no
// temporary per iteration (the libtorch path allocates several M x N tensors
// per half-iteration). Kernels are compiled for AVX-512F, AVX2 and plain
// x86-64 and picked at run time (GCC target_clones). Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

// What one call did: scaling iterations on the kept kernel, iterations run in
// the log domain because a row sum would have underflowed there, and columns
// whose log-sum-exp was recomputed exactly (summed over iterations).
struct FusedSinkhornStats {
  int scaling_iterations = 0;
  int log_domain_iterations = 0;
  int64_t exact_columns = 0;
  bool bfloat16_kernel = false;  // the scaling iterations' kernel was stored in bfloat16
};

// How the kept kernel K = exp(Z - row max) of the scaling iterations is
// stored. Each iteration streams K once, and at 2,048 keypoints its 17 MB
// come from memory: bfloat16 halves that traffic (the iterations ran at the
// memory's rate, ~21 GB/s per core here) at a relative rounding of 2^-9 per
// entry (the row maximum, 1, exactly), which moves the potentials by well
// under that. Float32: the default and the float32 engine's; bfloat16 needs
// AVX-512 (BW) and falls back to float32 without it (see the stats).
enum class SinkhornKernelStorage { kFloat32, kBfloat16 };

// couplings: [(M+1) x (N+1)] row-major float32, the scores with the dustbin
// row and column filled in (as LogOptimalTransport builds them). On return it
// holds the log assignment with log(M+N) added back, as the official
// `log_optimal_transport`. `num_threads` >= 1 (OpenMP, the pool libtorch uses).
void FusedLogSinkhornInPlace(float* couplings, int64_t m, int64_t n, int iterations, int num_threads,
                             FusedSinkhornStats* stats = nullptr,
                             SinkhornKernelStorage storage = SinkhornKernelStorage::kFloat32);

}  // namespace sceneglue
