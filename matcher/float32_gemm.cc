#include "matcher/float32_gemm.h"

#include <oneapi/dnnl/dnnl.h>

#include <algorithm>

#include "util/error.h"

namespace sceneglue {

void GemmFloat32(GemmTranspose transpose_a, GemmTranspose transpose_b, int64_t m, int64_t n, int64_t k, float alpha,
                 const float* a, int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  const bool ta = transpose_a == GemmTranspose::kYes, tb = transpose_b == GemmTranspose::kYes;
  SG_CHECK(m >= 0 && n >= 0 && k >= 0, "float32 gemm: bad sizes ", m, " x ", n, " x ", k);
  // A row of a stored matrix must hold the op's columns (or rows, transposed).
  SG_CHECK(lda >= std::max<int64_t>(1, ta ? m : k) && ldb >= std::max<int64_t>(1, tb ? k : n) &&
               ldc >= std::max<int64_t>(1, n),
           "float32 gemm: strides lda ", lda, " ldb ", ldb, " ldc ", ldc, " too small for ", m, " x ", n, " x ", k,
           ta ? " (a transposed)" : "", tb ? " (b transposed)" : "");
  if (m == 0 || n == 0) return;
  SG_CHECK(a != nullptr && b != nullptr && c != nullptr, "float32 gemm: null operand");
  const dnnl_status_t status = dnnl_sgemm(ta ? 'T' : 'N', tb ? 'T' : 'N', m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
  SG_CHECK(status == dnnl_success, "float32 gemm: oneDNN sgemm failed with status ", static_cast<int>(status), " on ",
           m, " x ", n, " x ", k);
}

}  // namespace sceneglue
