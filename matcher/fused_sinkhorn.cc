#include "matcher/fused_sinkhorn.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Fixed row partitions, each with its own column accumulators, merged in
// order at the end of an iteration: the result does not depend on the
// number of threads.
constexpr int64_t kRowPartitions = 8;
// Below every real score, above -FLT_MAX so that differences stay finite.
constexpr float kNegativeLarge = -1e30f;
// Log-domain iterations: a column sum below this may contain entries that
// FastExp2 clamped at 2^-125 ~ 2e-38 (their share stays under 1e-9 above
// it): such a column's log-sum-exp is recomputed exactly.
constexpr float kMinColumnSum = 1e-25f;
// Scaling iterations (see FusedLogSinkhornInPlace): column weights below
// this are set to zero (their products would be denormal; what they drop
// is < cols * 1e-30 per row sum) ...
constexpr float kMinColumnWeight = 1e-30f;
// ... so a row sum must stay above this for that loss to be < 1e-7 of it;
// a smaller one sends the iteration to the log domain.
constexpr float kMinScaledRowSum = 1e-20f;
// A scaled column sum collects K_ij mu_i / R_i <= mu_i * 1e20, where K's
// clamped entries add <= rows * 2.4e-38 * 1e20: above this that is < 1e-7
// of the sum; below it (or non-finite) the column is recomputed exactly.
constexpr float kMinScaledColumnSum = 1e-9f;

#define SG_SINKHORN_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// The row pass of one row: weights[j] = exp(row[j] + v[j] - shift) with
// shift = max_j (row[j] + v[j]); returns shift, *sum = sum_j weights[j].
// The exponential as 2^((row[j] + v[j] - shift) log2 e): the difference first,
// exact near the maximum.
SG_SINKHORN_CLONES float RowExpWeights(const float* row, const float* v, int64_t length, float* weights, float* sum) {
  float max_value = kNegativeLarge;
#pragma omp simd reduction(max : max_value)
  for (int64_t j = 0; j < length; ++j) max_value = FastMax(max_value, row[j] + v[j]);
  const float log2e = exp_constants::kLog2e;
  float total = 0.0f;
#pragma omp simd reduction(+ : total)
  for (int64_t j = 0; j < length; ++j) {
    weights[j] = FastExp2((row[j] + v[j] - max_value) * log2e);
    total += weights[j];
  }
  *sum = total;
  return max_value;
}

// kernel[j] = exp(row[j] - max_j row[j]); returns the maximum.
SG_SINKHORN_CLONES float RowKernel(const float* row, int64_t length, float* kernel) {
  float max_value = kNegativeLarge;
#pragma omp simd reduction(max : max_value)
  for (int64_t j = 0; j < length; ++j) max_value = FastMax(max_value, row[j]);
  const float log2e = exp_constants::kLog2e;
#pragma omp simd
  for (int64_t j = 0; j < length; ++j) kernel[j] = FastExp2((row[j] - max_value) * log2e);
  return max_value;
}

SG_SINKHORN_CLONES float Dot(const float* a, const float* b, int64_t length) {
  float total = 0.0f;
#pragma omp simd reduction(+ : total)
  for (int64_t j = 0; j < length; ++j) total += a[j] * b[j];
  return total;
}

// accumulator[j] += scale * weights[j].
SG_SINKHORN_CLONES void AccumulateScaled(const float* weights, float scale, int64_t length, float* accumulator) {
#pragma omp simd
  for (int64_t j = 0; j < length; ++j) accumulator[j] += scale * weights[j];
}

// row[j] += shift + v[j].
SG_SINKHORN_CLONES void AddPotentials(float* row, float shift, const float* v, int64_t length) {
#pragma omp simd
  for (int64_t j = 0; j < length; ++j) row[j] += shift + v[j];
}

// The bfloat16 kernel's row operations (AVX-512 BW, VL): 16 entries widened to
// floats per step, the tail masked.
#define SG_SINKHORN_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl")))

SG_SINKHORN_AVX512 inline __m512 LoadBfloat16Lanes(const uint16_t* source, __mmask16 lanes) {
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lanes, source)), 16));
}
SG_SINKHORN_AVX512 inline __mmask16 TailLanes(int64_t remaining) {
  return remaining >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << remaining) - 1u);
}

// sum_j kernel[j] * w[j], four vectors of partial sums.
SG_SINKHORN_AVX512 float DotBfloat16(const uint16_t* kernel, const float* w, int64_t length) {
  __m512 acc[4] = {_mm512_setzero_ps(), _mm512_setzero_ps(), _mm512_setzero_ps(), _mm512_setzero_ps()};
  int64_t j = 0;
  for (; j + 64 <= length; j += 64) {
    for (int q = 0; q < 4; ++q) {
      acc[q] = _mm512_fmadd_ps(LoadBfloat16Lanes(kernel + j + 16 * q, 0xFFFF), _mm512_loadu_ps(w + j + 16 * q), acc[q]);
    }
  }
  for (; j < length; j += 16) {
    const __mmask16 lanes = TailLanes(length - j);
    acc[0] = _mm512_fmadd_ps(LoadBfloat16Lanes(kernel + j, lanes), _mm512_maskz_loadu_ps(lanes, w + j), acc[0]);
  }
  return _mm512_reduce_add_ps(_mm512_add_ps(_mm512_add_ps(acc[0], acc[1]), _mm512_add_ps(acc[2], acc[3])));
}

// accumulator[j] += scale * kernel[j].
SG_SINKHORN_AVX512 void AccumulateScaledBfloat16(const uint16_t* kernel, float scale, int64_t length,
                                                 float* accumulator) {
  const __m512 factor = _mm512_set1_ps(scale);
  for (int64_t j = 0; j < length; j += 16) {
    const __mmask16 lanes = TailLanes(length - j);
    const __m512 sum =
        _mm512_fmadd_ps(LoadBfloat16Lanes(kernel + j, lanes), factor, _mm512_maskz_loadu_ps(lanes, accumulator + j));
    _mm512_mask_storeu_ps(accumulator + j, lanes, sum);
  }
}

bool CpuHasAvx512Bw() {
  static const bool has =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  return has;
}

// Row operations on a kept kernel of either storage.
inline float KernelDot(const float* kernel, const float* w, int64_t length) { return Dot(kernel, w, length); }
inline float KernelDot(const uint16_t* kernel, const float* w, int64_t length) {
  return DotBfloat16(kernel, w, length);
}
inline void KernelAccumulate(const float* kernel, float scale, int64_t length, float* accumulator) {
  AccumulateScaled(kernel, scale, length, accumulator);
}
inline void KernelAccumulate(const uint16_t* kernel, float scale, int64_t length, float* accumulator) {
  AccumulateScaledBfloat16(kernel, scale, length, accumulator);
}
// A float row of the kernel into its storage (bfloat16: nearest even).
inline void StoreKernelRow(const float* row, int64_t length, float* out) { std::copy(row, row + length, out); }
inline void StoreKernelRow(const float* row, int64_t length, uint16_t* out) {
  for (int64_t j = 0; j < length; ++j) out[j] = FloatToBfloat16(row[j]);
}

// Products of tiny weights are flushed to zero instead of taking the slow
// denormal path; the caller's floating-point mode is restored on exit.
class FlushDenormalsScope {
 public:
  FlushDenormalsScope() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~FlushDenormalsScope() { _mm_setcsr(saved_); }
  FlushDenormalsScope(const FlushDenormalsScope&) = delete;
  FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;

 private:
  static constexpr unsigned kFlushToZero = 0x8000;
  static constexpr unsigned kDenormalsAreZero = 0x0040;
  unsigned saved_;
};

// The problem and its potentials: P_ij = exp(Z_ij + u_i + v_j).
class SinkhornProblem {
 public:
  SinkhornProblem(float* couplings, int64_t m, int64_t n, int num_threads)
      : z_(couplings),
        m_(m),
        n_(n),
        rows_(m + 1),
        cols_(n + 1),
        threads_(num_threads),
        norm_(-std::log(static_cast<float>(m + n))),
        log_mu_dustbin_(std::log(static_cast<float>(n)) + norm_),
        log_nu_dustbin_(std::log(static_cast<float>(m)) + norm_),
        partitions_(std::min<int64_t>(kRowPartitions, rows_)),
        u_(rows_, 0.0f),
        v_(cols_, 0.0f),
        column_sums_(partitions_ * cols_) {}

  // Log-domain iteration: the row pass's exponentials give the column pass
  // too. With E_ij = exp(Z_ij + v_j - r_i), s_i = sum_j E_ij and
  // u_i = log mu_i - r_i - log s_i,
  //   sum_i exp(Z_ij + u_i) = exp(-v_j) * sum_i E_ij * mu_i / s_i,
  // so v_j <- log nu_j + v_j - log C_j with C_j = sum_i E_ij mu_i / s_i.
  void LogDomainIteration() {
#pragma omp parallel num_threads(threads_)
    {
      FlushDenormalsScope flush;
      std::vector<float> weights(cols_);  // one row's E_ij, in L1
#pragma omp for schedule(static)
      for (int64_t p = 0; p < partitions_; ++p) {
        float* sums = ZeroedSums(p);
        for (int64_t i = FirstRow(p); i < FirstRow(p + 1); ++i) {
          float row_sum;
          const float shift = RowExpWeights(Row(i), v_.data(), cols_, weights.data(), &row_sum);
          u_[i] = LogMu(i) - shift - std::log(row_sum);
          AccumulateScaled(weights.data(), std::exp(LogMu(i)) / row_sum, cols_, sums);
        }
      }
    }
    UpdateColumns(/*shift=*/0.0f, /*use_old_v=*/true, kMinColumnSum);
  }

  // K_ij = exp(Z_ij - a_i), a_i = max_j Z_ij, once for all scaling iterations.
  void BuildKernel(std::vector<float>& kernel) {
    kernel.resize(rows_ * cols_);
    row_max_.resize(rows_);
#pragma omp parallel for num_threads(threads_) schedule(static)
    for (int64_t i = 0; i < rows_; ++i) row_max_[i] = RowKernel(Row(i), cols_, kernel.data() + i * cols_);
  }
  // The same rounded to bfloat16 (through a float row in L1).
  void BuildKernel(std::vector<uint16_t>& kernel) {
    kernel.resize(rows_ * cols_);
    row_max_.resize(rows_);
#pragma omp parallel num_threads(threads_)
    {
      std::vector<float> row(cols_);
#pragma omp for schedule(static)
      for (int64_t i = 0; i < rows_; ++i) {
        row_max_[i] = RowKernel(Row(i), cols_, row.data());
        StoreKernelRow(row.data(), cols_, kernel.data() + i * cols_);
      }
    }
  }

  // Scaling iteration on K: with b = max_j v_j and w_j = exp(v_j - b) <= 1,
  //   R_i = sum_j K_ij w_j,  u_i = log mu_i - a_i - b - log R_i,
  //   C_j = sum_i K_ij mu_i / R_i = exp(b) sum_i exp(Z_ij + u_i),  v_j <- log nu_j + b - log C_j:
  // the log-domain iteration's values without an exponential per entry (two
  // multiply-adds on a row that stays in L1). Returns false, with u and v
  // untouched, where a row sum is too small for the flushed weights.
  template <typename Storage>
  bool ScalingIteration(const std::vector<Storage>& kernel) {
    const float b = *std::max_element(v_.begin(), v_.end());
    std::vector<float> w(cols_);
    for (int64_t j = 0; j < cols_; ++j) {
      const float weight = std::exp(v_[j] - b);
      w[j] = weight >= kMinColumnWeight ? weight : 0.0f;
    }
    std::vector<float> new_u(rows_);
    bool row_sums_ok = true;
#pragma omp parallel num_threads(threads_) reduction(&& : row_sums_ok)
    {
      FlushDenormalsScope flush;
#pragma omp for schedule(static)
      for (int64_t p = 0; p < partitions_; ++p) {
        float* sums = ZeroedSums(p);
        for (int64_t i = FirstRow(p); i < FirstRow(p + 1); ++i) {
          const Storage* k = kernel.data() + i * cols_;
          const float row_sum = KernelDot(k, w.data(), cols_);
          if (!(row_sum >= kMinScaledRowSum)) {
            row_sums_ok = false;
            break;
          }
          new_u[i] = LogMu(i) - row_max_[i] - b - std::log(row_sum);
          KernelAccumulate(k, std::exp(LogMu(i)) / row_sum, cols_, sums);
        }
      }
    }
    if (!row_sums_ok) return false;
    u_ = new_u;
    UpdateColumns(b, /*use_old_v=*/false, kMinScaledColumnSum);
    return true;
  }

  int64_t exact_columns() const { return exact_columns_; }

  // Z_ij + u_i + v_j - log(1 / (M + N)): the official log assignment.
  void WriteLogAssignment() {
#pragma omp parallel for num_threads(threads_) schedule(static)
    for (int64_t i = 0; i < rows_; ++i) AddPotentials(Row(i), u_[i] - norm_, v_.data(), cols_);
  }

 private:
  float* Row(int64_t i) const { return z_ + i * cols_; }
  int64_t FirstRow(int64_t p) const { return p * rows_ / partitions_; }
  float LogMu(int64_t i) const { return i < m_ ? norm_ : log_mu_dustbin_; }
  float LogNu(int64_t j) const { return j < n_ ? norm_ : log_nu_dustbin_; }
  float* ZeroedSums(int64_t p) {
    float* sums = column_sums_.data() + p * cols_;
    std::fill(sums, sums + cols_, 0.0f);
    return sums;
  }

  // v_j <- log nu_j + (v_j or shift) - log C_j from the merged partition sums;
  // a sum below min_sum or not finite gets the exact log-sum-exp over Z + u.
  void UpdateColumns(float shift, bool use_old_v, float min_sum) {
    constexpr float kMaxSum = std::numeric_limits<float>::max();
    int64_t exact = 0;
#pragma omp parallel for num_threads(threads_) schedule(static) reduction(+ : exact)
    for (int64_t j = 0; j < cols_; ++j) {
      float total = 0.0f;
      for (int64_t p = 0; p < partitions_; ++p) total += column_sums_[p * cols_ + j];
      if (total >= min_sum && total <= kMaxSum) {
        v_[j] = LogNu(j) + (use_old_v ? v_[j] : shift) - std::log(total);
      } else {
        ++exact;
        float max_value = kNegativeLarge;
        for (int64_t i = 0; i < rows_; ++i) max_value = FastMax(max_value, Row(i)[j] + u_[i]);
        double sum = 0.0;
        for (int64_t i = 0; i < rows_; ++i) sum += std::exp(static_cast<double>(Row(i)[j] + u_[i] - max_value));
        v_[j] = LogNu(j) - (max_value + static_cast<float>(std::log(sum)));
      }
    }
    exact_columns_ += exact;
  }

  float* z_;
  int64_t m_, n_, rows_, cols_;
  int threads_;
  float norm_, log_mu_dustbin_, log_nu_dustbin_;
  int64_t partitions_;
  std::vector<float> u_, v_, column_sums_, row_max_;
  int64_t exact_columns_ = 0;
};

}  // namespace

// Scaling iterations on K = exp(Z - row max), kept for the whole call (one
// exponential per entry in all, not per iteration); an iteration whose row
// sums would underflow runs in the log domain instead (both keep the same
// log potentials u, v, so they mix freely).
namespace {

template <typename Storage>
void RunIterations(SinkhornProblem& problem, std::vector<Storage>& kernel, int iterations, FusedSinkhornStats& result) {
  problem.BuildKernel(kernel);
  for (int it = 0; it < iterations; ++it) {
    if (problem.ScalingIteration(kernel)) {
      ++result.scaling_iterations;
    } else {
      problem.LogDomainIteration();
      ++result.log_domain_iterations;
    }
  }
}

}  // namespace

void FusedLogSinkhornInPlace(float* couplings, int64_t m, int64_t n, int iterations, int num_threads,
                             FusedSinkhornStats* stats, SinkhornKernelStorage storage) {
  SG_CHECK(couplings != nullptr && m >= 0 && n >= 0, "fused sinkhorn: bad matrix ", m, " x ", n);
  SG_CHECK(iterations >= 0 && num_threads >= 1, "fused sinkhorn: iterations ", iterations, " threads ", num_threads);
  SinkhornProblem problem(couplings, m, n, num_threads);
  FusedSinkhornStats result;
  if (iterations > 0) {
    // Reused across calls: a fresh [(M+1) x (N+1)] buffer per pair costs its page faults every time.
    if (storage == SinkhornKernelStorage::kBfloat16 && CpuHasAvx512Bw()) {
      thread_local std::vector<uint16_t> kernel;
      RunIterations(problem, kernel, iterations, result);
      result.bfloat16_kernel = true;
    } else {
      thread_local std::vector<float> kernel;
      RunIterations(problem, kernel, iterations, result);
    }
  }
  problem.WriteLogAssignment();
  result.exact_columns = problem.exact_columns();
  if (stats != nullptr) *stats = result;
}

}  // namespace sceneglue
