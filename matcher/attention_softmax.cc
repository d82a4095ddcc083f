#include "matcher/attention_softmax.h"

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

template <typename Storage>
void ExpShiftRows(Storage* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                  int num_threads, float* shifts) {
  SG_CHECK(rows != nullptr && inverse_sums != nullptr && num_rows >= 0 && cols > 0,
           "attention softmax: bad tile ", num_rows, " x ", cols);
  SG_CHECK(scale > 0.0f && num_threads >= 1, "attention softmax: scale ", scale, " threads ", num_threads);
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
  ExpShiftRows(rows, num_rows, cols, scale, inverse_sums, num_threads, shifts);
}

void ExpShiftRowsInPlace(uint16_t* rows, int64_t num_rows, int64_t cols, float scale, float* inverse_sums,
                         int num_threads, float* shifts) {
  ExpShiftRows(rows, num_rows, cols, scale, inverse_sums, num_threads, shifts);
}

}  // namespace sceneglue
