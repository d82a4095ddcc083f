// float32 GEMMs of the fast engine through oneDNN's sgemm: its AVX-512
// kernels run where the CPU has them (about twice OpenBLAS's Haswell kernels,
// which libtorch's float32 matmul calls; docs/BENCHMARKS.md). Row-major, as
// oneDNN's C API. Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

enum class GemmTranspose { kNo, kYes };

// c = alpha * op(a) * op(b) + beta * c; op(a) is [m x k], op(b) [k x n],
// c [m x n]; lda, ldb, ldc are the row strides of a, b and c as stored.
// Threads: OpenMP's current count (libtorch's pool). Throws on bad sizes or
// strides, naming them.
void GemmFloat32(GemmTranspose transpose_a, GemmTranspose transpose_b, int64_t m, int64_t n, int64_t k, float alpha,
                 const float* a, int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc);

}  // namespace sceneglue
