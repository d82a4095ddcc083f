#include "matcher/attention_softmax.h"

#include <immintrin.h>

#include <type_traits>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr float kNegativeLarge = -1e30f;

#define SG_SOFTMAX_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// values[j] <- exp(scale * values[j] - shift), returns their sum. Inlined
// into each clone below, so it is compiled for that clone's instruction set.
template <bool kForBfloat16>
__attribute__((always_inline)) inline float ExpAndSumInPlace(float* values, int64_t cols, float scale, float shift) {
  float sum = 0.0f;
#pragma omp simd reduction(+ : sum)
  for (int64_t j = 0; j < cols; ++j) {
    const float x = values[j] * scale - shift;
    const float weight = kForBfloat16 ? FastExpForBfloat16(x) : FastExp(x);
    values[j] = weight;
    sum += weight;
  }
  return sum;
}

// Both return 1 / sum and write the shift (scale * max) to *shift.
SG_SOFTMAX_CLONES float ExpShiftRow(float* row, int64_t cols, float scale, float* /*scratch*/, float* shift) {
  float max_value = kNegativeLarge;
#pragma omp simd reduction(max : max_value)
  for (int64_t j = 0; j < cols; ++j) max_value = FastMax(max_value, row[j]);
  *shift = max_value * scale;
  return 1.0f / ExpAndSumInPlace<false>(row, cols, scale, *shift);
}

// Through a float copy of the row (in L1): mixed 16/32-bit lanes in one
// loop vectorise badly, plain loops well. The copy pass also finds the maximum.
SG_SOFTMAX_CLONES float ExpShiftRow(uint16_t* row, int64_t cols, float scale, float* scratch, float* shift) {
  float max_value = kNegativeLarge;
#pragma omp simd reduction(max : max_value)
  for (int64_t j = 0; j < cols; ++j) {
    scratch[j] = Bfloat16ToFloat(row[j]);
    max_value = FastMax(max_value, scratch[j]);
  }
  *shift = max_value * scale;
  const float sum = ExpAndSumInPlace<true>(scratch, cols, scale, *shift);
#pragma omp simd
  for (int64_t j = 0; j < cols; ++j) row[j] = FloatToBfloat16(scratch[j]);
  return 1.0f / sum;
}

// The bfloat16 row on CPUs with AVX512-BF16 (Zen 4, Sapphire Rapids): two
// passes over the row, no float copy, hardware rounding to bfloat16
// (vcvtneps2bf16 rounds to nearest even, as FloatToBfloat16). The same
// polynomial as FastExpForBfloat16, lane by lane; the compilers contract the
// two differently, so a weight may round to the neighbouring bfloat16 (the
// test bounds it). Tails through masked loads and stores.
#define SG_AVX512_BF16 __attribute__((target("avx512f,avx512bw,avx512vl,avx512bf16")))

SG_AVX512_BF16 inline __m512 LoadBfloat16x16(const uint16_t* source, __mmask16 lanes) {
  const __m256i bits = _mm256_maskz_loadu_epi16(lanes, source);
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(bits), 16));
}

// FastExpForBfloat16 (SplitExpArgument, its polynomial) on 16 lanes.
SG_AVX512_BF16 inline __m512 ExpForBfloat16x16(__m512 x) {
  using namespace exp_constants;
  const __m512 rounding_shift = _mm512_set1_ps(kRoundingShift);
  x = _mm512_min_ps(_mm512_max_ps(x, _mm512_set1_ps(kMinArgument)), _mm512_set1_ps(kMaxArgument));
  const __m512 k = _mm512_sub_ps(_mm512_fmadd_ps(x, _mm512_set1_ps(kLog2e), rounding_shift), rounding_shift);
  __m512 r = _mm512_fnmadd_ps(k, _mm512_set1_ps(kLn2High), x);
  r = _mm512_fnmadd_ps(k, _mm512_set1_ps(kLn2Low), r);
  __m512 p = _mm512_fmadd_ps(_mm512_set1_ps(kBfloat16C4), r, _mm512_set1_ps(kBfloat16C3));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(kBfloat16C2));
  const __m512 y = _mm512_add_ps(_mm512_fmadd_ps(_mm512_mul_ps(p, r), r, r), _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(y, k);  // y * 2^k, k integral
}

SG_AVX512_BF16 float ExpShiftRowAvx512Bf16(uint16_t* row, int64_t cols, float scale, float* shift) {
  constexpr int64_t kLanes = 16;
  const auto tail_mask = [cols](int64_t j) {
    return cols - j >= kLanes ? __mmask16(0xFFFF) : __mmask16((1u << (cols - j)) - 1u);
  };
  __m512 max_lanes = _mm512_set1_ps(kNegativeLarge);
  for (int64_t j = 0; j < cols; j += kLanes) {
    const __mmask16 lanes = tail_mask(j);
    max_lanes = _mm512_mask_max_ps(max_lanes, lanes, max_lanes, LoadBfloat16x16(row + j, lanes));
  }
  *shift = _mm512_reduce_max_ps(max_lanes) * scale;
  const __m512 scale_lanes = _mm512_set1_ps(scale), shift_lanes = _mm512_set1_ps(*shift);
  __m512 sum_lanes = _mm512_setzero_ps();
  for (int64_t j = 0; j < cols; j += kLanes) {
    const __mmask16 lanes = tail_mask(j);
    const __m512 x = _mm512_fmsub_ps(LoadBfloat16x16(row + j, lanes), scale_lanes, shift_lanes);
    const __m512 weight = ExpForBfloat16x16(x);
    sum_lanes = _mm512_mask_add_ps(sum_lanes, lanes, sum_lanes, weight);
    _mm256_mask_storeu_epi16(row + j, lanes, (__m256i)_mm512_cvtneps_pbh(weight));
  }
  return 1.0f / _mm512_reduce_add_ps(sum_lanes);
}

bool CpuHasAvx512Bf16() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bf16");
  return has;
}

template <typename Storage>
void ExpShiftRows(Storage* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                  int num_threads, float* shifts, bool allow_avx512_bf16) {
  SG_CHECK(rows != nullptr && inverse_sums != nullptr && num_rows >= 0 && cols > 0,
           "attention softmax: bad tile ", num_rows, " x ", cols);
  SG_CHECK(scale > 0.0f && num_threads >= 1, "attention softmax: scale ", scale, " threads ", num_threads);
  if constexpr (std::is_same<Storage, uint16_t>::value) {
    if (allow_avx512_bf16 && CpuHasAvx512Bf16()) {
#pragma omp parallel for num_threads(num_threads) schedule(static)
      for (int64_t r = 0; r < num_rows; ++r) {
        float shift;
        inverse_sums[r] = ExpShiftRowAvx512Bf16(rows + r * cols, cols, scale, &shift);
        if (shifts != nullptr) shifts[r] = shift;
      }
      return;
    }
  }
#pragma omp parallel num_threads(num_threads)
  {
    std::vector<float> scratch(std::is_same<Storage, float>::value ? 0 : cols);
#pragma omp for schedule(static)
    for (int64_t r = 0; r < num_rows; ++r) {
      float shift;
      inverse_sums[r] = ExpShiftRow(rows + r * cols, cols, scale, scratch.data(), &shift);
      if (shifts != nullptr) shifts[r] = shift;
    }
  }
}

}  // namespace

void ExpShiftRowsInPlace(float* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                         int num_threads, float* shifts) {
  ExpShiftRows(rows, num_rows, cols, scale, inverse_sums, num_threads, shifts, /*allow_avx512_bf16=*/false);
}

void ExpShiftRowsInPlace(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                         int num_threads, float* shifts) {
  ExpShiftRows(rows, num_rows, cols, scale, inverse_sums, num_threads, shifts, /*allow_avx512_bf16=*/true);
}

void ExpShiftRowsInPlacePortable(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                                 int num_threads, float* shifts) {
  ExpShiftRows(rows, num_rows, cols, scale, inverse_sums, num_threads, shifts, /*allow_avx512_bf16=*/false);
}

bool AttentionSoftmaxHasAvx512Bf16Kernel() { return CpuHasAvx512Bf16(); }

}  // namespace sceneglue
