#include "refine/bicubic_interpolant.h"

#include <immintrin.h>

namespace sceneglue {

namespace {

#define SG_INTERPOLANT_AVX __attribute__((target("avx")))

// BicubicInterpolant::Spline on four lanes (one row of the support each), the
// same operations in the same order (separate multiplies and adds: no FMA).
SG_INTERPOLANT_AVX inline void SplineX4(__m256d p0, __m256d p1, __m256d p2, __m256d p3, __m256d x, __m256d* f,
                                        __m256d* dfdx) {
  const __m256d half = _mm256_set1_pd(0.5), two = _mm256_set1_pd(2.0), three = _mm256_set1_pd(3.0);
  const __m256d minus_p0 = _mm256_sub_pd(_mm256_setzero_pd(), p0);
  // a = 0.5 * (-p0 + 3 p1 - 3 p2 + p3)
  const __m256d a = _mm256_mul_pd(
      half,
      _mm256_add_pd(_mm256_sub_pd(_mm256_add_pd(minus_p0, _mm256_mul_pd(three, p1)), _mm256_mul_pd(three, p2)), p3));
  // b = 0.5 * (2 p0 - 5 p1 + 4 p2 - p3)
  const __m256d b = _mm256_mul_pd(
      half, _mm256_sub_pd(_mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(two, p0), _mm256_mul_pd(_mm256_set1_pd(5.0), p1)),
                                        _mm256_mul_pd(_mm256_set1_pd(4.0), p2)),
                          p3));
  const __m256d c = _mm256_mul_pd(half, _mm256_add_pd(minus_p0, p2));
  *f = _mm256_add_pd(p1, _mm256_mul_pd(x, _mm256_add_pd(c, _mm256_mul_pd(x, _mm256_add_pd(b, _mm256_mul_pd(x, a))))));
  *dfdx = _mm256_add_pd(
      c, _mm256_mul_pd(x, _mm256_add_pd(_mm256_mul_pd(two, b), _mm256_mul_pd(_mm256_mul_pd(three, a), x))));
}

SG_INTERPOLANT_AVX void EvaluateManyAvx(const BicubicInterpolant& in, const double* r, const double* c, int n,
                                        double* f, double* dfdr, double* dfdc) {
  float tile[16];
  for (int k = 0; k < n; ++k) {
    const int row = static_cast<int>(std::floor(r[k]));
    const int col = static_cast<int>(std::floor(c[k]));
    long stride = 0;
    const float* p = in.Support(row - 1, col - 1, tile, &stride);
    // Columns of the support across its four rows: lane k = row k.
    __m128 r0 = _mm_loadu_ps(p), r1 = _mm_loadu_ps(p + stride), r2 = _mm_loadu_ps(p + 2 * stride),
           r3 = _mm_loadu_ps(p + 3 * stride);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    __m256d rows_f, rows_dc;
    SplineX4(_mm256_cvtps_pd(r0), _mm256_cvtps_pd(r1), _mm256_cvtps_pd(r2), _mm256_cvtps_pd(r3),
             _mm256_set1_pd(c[k] - col), &rows_f, &rows_dc);
    // Down the column: lanes (value, column derivative) of each row, the
    // spline's value giving (f, dfdc) and its derivative dfdr.
    const __m256d even = _mm256_unpacklo_pd(rows_f, rows_dc), odd = _mm256_unpackhi_pd(rows_f, rows_dc);
    __m256d out_f, out_d;
    const __m128d q0 = _mm256_castpd256_pd128(even), q2 = _mm256_extractf128_pd(even, 1);
    const __m128d q1 = _mm256_castpd256_pd128(odd), q3 = _mm256_extractf128_pd(odd, 1);
    SplineX4(_mm256_set_m128d(q0, q0), _mm256_set_m128d(q1, q1), _mm256_set_m128d(q2, q2), _mm256_set_m128d(q3, q3),
             _mm256_set1_pd(r[k] - row), &out_f, &out_d);
    alignas(32) double value[4], derivative[4];
    _mm256_store_pd(value, out_f);
    _mm256_store_pd(derivative, out_d);
    f[k] = value[0];
    dfdc[k] = value[1];
    dfdr[k] = derivative[0];
  }
}

}  // namespace

void BicubicInterpolant::EvaluateMany(const double* r, const double* c, int n, double* f, double* dfdr,
                                      double* dfdc) const {
  static const bool has_avx = __builtin_cpu_supports("avx");
  if (has_avx) {
    EvaluateManyAvx(*this, r, c, n, f, dfdr, dfdc);
    return;
  }
  for (int k = 0; k < n; ++k) Evaluate(r[k], c[k], &f[k], &dfdr[k], &dfdc[k]);
}

}  // namespace sceneglue
