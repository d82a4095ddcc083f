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
// bfloat16 results: as 2^(values[j] * scale log2 e - shift log2 e).
template <bool kForBfloat16>
__attribute__((always_inline)) inline float ExpAndSumInPlace(float* values, int64_t cols, float scale, float shift) {
  float sum = 0.0f;
  if constexpr (kForBfloat16) {
    const float scale2 = scale * exp_constants::kLog2e, shift2 = shift * exp_constants::kLog2e;
#pragma omp simd reduction(+ : sum)
    for (int64_t j = 0; j < cols; ++j) {
      const float weight = FastExp2ForBfloat16(values[j] * scale2 - shift2);
      values[j] = weight;
      sum += weight;
    }
  } else {
#pragma omp simd reduction(+ : sum)
    for (int64_t j = 0; j < cols; ++j) {
      const float weight = FastExp(values[j] * scale - shift);
      values[j] = weight;
      sum += weight;
    }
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
// polynomial as FastExp2ForBfloat16, lane by lane; the compilers contract the
// two differently, so a weight may round to the neighbouring bfloat16 (the
// test bounds it). Tails through masked loads and stores.
#define SG_AVX512_BF16 __attribute__((target("avx512f,avx512bw,avx512vl,avx512bf16")))

SG_AVX512_BF16 inline __m512 LoadBfloat16x16(const uint16_t* source, __mmask16 lanes) {
  const __m256i bits = _mm256_maskz_loadu_epi16(lanes, source);
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(bits), 16));
}

// FastExp2ForBfloat16 on 16 lanes for the softmax's t <= 0 (the row's
// maximum is subtracted): the lower clamp only; the rounding by vrndscaleps,
// 2^k by vscalefps (exact for integral k, as the portable kernel's exponent
// bits).
SG_AVX512_BF16 inline __m512 Exp2ForBfloat16x16(__m512 t) {
  using namespace exp_constants;
  t = _mm512_max_ps(t, _mm512_set1_ps(kMinExp2Argument));
  const __m512 k = _mm512_roundscale_ps(t, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512 f = _mm512_sub_ps(t, k);
  __m512 p = _mm512_fmadd_ps(_mm512_set1_ps(kExp2C3), f, _mm512_set1_ps(kExp2C2));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(kExp2C1));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(kExp2C0));
  return _mm512_scalef_ps(p, k);
}

// A bfloat16's bits as a signed 16-bit integer that orders like the values
// (sign-magnitude to two's complement: negative values' magnitude bits
// flipped); its own inverse. NaN with the sign bit clear orders above +inf.
SG_AVX512_BF16 inline __m512i Bfloat16OrderKeys(__m512i bits) {
  return _mm512_xor_si512(bits, _mm512_and_si512(_mm512_srai_epi16(bits, 15), _mm512_set1_epi16(0x7FFF)));
}

// The row's largest bfloat16 on integer keys, 64 lanes per step in two
// accumulators (half the work of converting to float first), the tail
// masked; exact, as the float maximum.
SG_AVX512_BF16 float MaxOfBfloat16Row(const uint16_t* row, int64_t cols) {
  constexpr int64_t kLanes = 32;
  __m512i max_a = _mm512_set1_epi16(INT16_MIN), max_b = max_a;
  int64_t j = 0;
  for (; j + 2 * kLanes <= cols; j += 2 * kLanes) {
    max_a = _mm512_max_epi16(max_a, Bfloat16OrderKeys(_mm512_loadu_si512(row + j)));
    max_b = _mm512_max_epi16(max_b, Bfloat16OrderKeys(_mm512_loadu_si512(row + j + kLanes)));
  }
  for (; j < cols; j += kLanes) {
    const __mmask32 lanes = cols - j >= kLanes ? ~__mmask32(0) : __mmask32((1u << (cols - j)) - 1u);
    max_a = _mm512_mask_max_epi16(max_a, lanes, max_a, Bfloat16OrderKeys(_mm512_maskz_loadu_epi16(lanes, row + j)));
  }
  const __m512i max_keys = _mm512_max_epi16(max_a, max_b);
  // Across the lanes in 32-bit (the 16-bit reduction has no intrinsic).
  const __m512i wide = _mm512_max_epi32(_mm512_cvtepi16_epi32(_mm512_castsi512_si256(max_keys)),
                                        _mm512_cvtepi16_epi32(_mm512_extracti64x4_epi64(max_keys, 1)));
  const int16_t best = static_cast<int16_t>(_mm512_reduce_max_epi32(wide));
  const uint16_t bits = static_cast<uint16_t>(best ^ ((best >> 15) & 0x7FFF));  // the key's inverse
  return Bfloat16ToFloat(bits);
}

// 32 bfloat16 per step by one 512-bit load: a 32-bit lane's low half is an
// even element, its high half the next (odd) one, each a float once shifted
// or masked in place; the two weight vectors go back the same way, so the
// order of the row is kept without a permute. 13% faster than 16 per step
// (the conversions were half its instructions); the tail 16 at a time, masked.
SG_AVX512_BF16 float ExpShiftRowAvx512Bf16(uint16_t* row, int64_t cols, float scale, float* shift,
                                           const float* known_max = nullptr) {
  constexpr int64_t kLanes = 16;
  *shift = (known_max != nullptr ? *known_max : MaxOfBfloat16Row(row, cols)) * scale;
  const __m512 scale_lanes = _mm512_set1_ps(scale * exp_constants::kLog2e);
  const __m512 shift_lanes = _mm512_set1_ps(*shift * exp_constants::kLog2e);
  const __m512i high_halves = _mm512_set1_epi32(static_cast<int32_t>(0xFFFF0000u));
  __m512 sum_even = _mm512_setzero_ps(), sum_odd = _mm512_setzero_ps();
  int64_t j = 0;
  for (; j + 2 * kLanes <= cols; j += 2 * kLanes) {
    const __m512i bits = _mm512_loadu_si512(row + j);
    const __m512 even = _mm512_castsi512_ps(_mm512_slli_epi32(bits, 16));
    const __m512 odd = _mm512_castsi512_ps(_mm512_and_si512(bits, high_halves));
    const __m512 weight_even = Exp2ForBfloat16x16(_mm512_fmsub_ps(even, scale_lanes, shift_lanes));
    const __m512 weight_odd = Exp2ForBfloat16x16(_mm512_fmsub_ps(odd, scale_lanes, shift_lanes));
    sum_even = _mm512_add_ps(sum_even, weight_even);
    sum_odd = _mm512_add_ps(sum_odd, weight_odd);
    const __m512i low = _mm512_cvtepu16_epi32((__m256i)_mm512_cvtneps_pbh(weight_even));
    const __m512i high = _mm512_slli_epi32(_mm512_cvtepu16_epi32((__m256i)_mm512_cvtneps_pbh(weight_odd)), 16);
    _mm512_storeu_si512(row + j, _mm512_or_si512(low, high));
  }
  for (; j < cols; j += kLanes) {
    const __mmask16 lanes = cols - j >= kLanes ? __mmask16(0xFFFF) : __mmask16((1u << (cols - j)) - 1u);
    const __m512 t = _mm512_fmsub_ps(LoadBfloat16x16(row + j, lanes), scale_lanes, shift_lanes);
    const __m512 weight = Exp2ForBfloat16x16(t);
    sum_even = _mm512_mask_add_ps(sum_even, lanes, sum_even, weight);
    _mm256_mask_storeu_epi16(row + j, lanes, (__m256i)_mm512_cvtneps_pbh(weight));
  }
  return 1.0f / _mm512_reduce_add_ps(_mm512_add_ps(sum_even, sum_odd));
}

bool CpuHasAvx512Bf16() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bf16");
  return has;
}

template <typename Storage>
void ExpShiftRows(Storage* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums, int num_threads,
                  float* shifts, bool allow_avx512_bf16) {
  SG_CHECK(rows != nullptr && inverse_sums != nullptr && num_rows >= 0 && cols > 0, "attention softmax: bad tile ",
           num_rows, " x ", cols);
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

void ExpShiftRowsInPlace(float* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums, int num_threads,
                         float* shifts) {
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

void ExpShiftRowsInPlaceFromMaxima(uint16_t* rows, int64_t num_rows, int64_t cols, int64_t row_stride, float scale,
                                   const float* row_max, float* inverse_sums, int num_threads, float* shifts) {
  SG_CHECK(CpuHasAvx512Bf16(), "attention softmax from maxima: needs AVX512-BF16");
  SG_CHECK(rows != nullptr && row_max != nullptr && inverse_sums != nullptr && num_rows >= 0 && cols > 0 &&
               row_stride >= cols,
           "attention softmax: bad tile ", num_rows, " x ", cols, " (row stride ", row_stride, ")");
  SG_CHECK(scale > 0.0f && num_threads >= 1, "attention softmax: scale ", scale, " threads ", num_threads);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t r = 0; r < num_rows; ++r) {
    float shift;
    inverse_sums[r] = ExpShiftRowAvx512Bf16(rows + r * row_stride, cols, scale, &shift, row_max + r);
    if (shifts != nullptr) shifts[r] = shift;
  }
}

}  // namespace sceneglue
