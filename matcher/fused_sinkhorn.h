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
};

// couplings: [(M+1) x (N+1)] row-major float32, the scores with the dustbin
// row and column filled in (as LogOptimalTransport builds them). On return it
// holds the log assignment with log(M+N) added back, as the official
// `log_optimal_transport`. `num_threads` >= 1 (OpenMP, the pool libtorch uses).
void FusedLogSinkhornInPlace(float* couplings, int64_t m, int64_t n, int iterations, int num_threads,
                             FusedSinkhornStats* stats = nullptr);

}  // namespace sceneglue
