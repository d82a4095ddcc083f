// Scalar building blocks of the hand-written CPU kernels (fused Sinkhorn,
// fused attention softmax), written so that GCC vectorises loops over them:
// branch-free, call-free, always inlined. Torch-free.
#pragma once

#include <cstdint>
#include <cstring>

namespace sceneglue {

__attribute__((always_inline)) inline float FastMax(float a, float b) { return a > b ? a : b; }

// The constants of the exponentials below, shared with the explicit-SIMD
// kernels (attention_softmax.cc) so that both compute the same function.
namespace exp_constants {
constexpr float kRoundingShift = 12582912.0f;  // 1.5 * 2^23: adding it rounds to an integer
constexpr float kMaxArgument = 88.3f, kMinArgument = -87.3f;
constexpr float kLog2e = 1.44269504088896341f;
constexpr float kLn2High = 0.693359375f, kLn2Low = -2.12194440e-4f;  // ln 2 = high + low
// 2^f ~ c0 + f (c1 + f (c2 + f c3)) on |f| <= 1/2 for bfloat16 results:
// minimax in relative error (7.5e-5, under bfloat16's rounding of 2^-9).
constexpr float kExp2C0 = 0.999928057f, kExp2C1 = 0.693261027f, kExp2C2 = 0.242611215f, kExp2C3 = 0.055171378f;
// 2^f on |f| <= 1/2 in float: degree-5 minimax (relative error 7.5e-8,
// 2.2e-7 with float rounding, as FastExp's Cephes polynomial).
constexpr float kExp2F0 = 1.00000012f, kExp2F1 = 0.693146944f, kExp2F2 = 0.240221202f, kExp2F3 = 0.0555071346f,
                kExp2F4 = 0.00967554934f, kExp2F5 = 0.00132764713f;
// FastExp2ForBfloat16's argument range: 2^t stays a normal float.
constexpr float kMinExp2Argument = -125.0f, kMaxExp2Argument = 127.0f;
}  // namespace exp_constants

// x = k ln2 + r with |r| <= ln2/2 (k integral, as a float), x clamped to
// float's exponent range. Rounding by the 1.5 * 2^23 trick keeps it
// branch- and call-free.
__attribute__((always_inline)) inline void SplitExpArgument(float x, float& k, float& r) {
  using namespace exp_constants;
  x = x < kMaxArgument ? x : kMaxArgument;  // ternaries, not std::min: they inline into the vector loop
  x = x > kMinArgument ? x : kMinArgument;
  k = (x * kLog2e + kRoundingShift) - kRoundingShift;
  r = x - k * kLn2High - k * kLn2Low;
}

// y * 2^k for the k of SplitExpArgument, by building the float 2^k from bits.
__attribute__((always_inline)) inline float TimesPowerOfTwo(float y, float k) {
  return y * __builtin_bit_cast(float, (static_cast<int32_t>(k) + 127) << 23);
}

// exp(x) in float: 2^k * p(r) with Cephes' degree-6 polynomial (relative
// error ~1e-7).
__attribute__((always_inline)) inline float FastExp(float x) {
  float k, r;
  SplitExpArgument(x, k, r);
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  return TimesPowerOfTwo(p * r * r + r + 1.0f, k);
}

// 2^t in float (relative error ~2e-7), t clamped to [-125, 127]: exp(x) as
// 2^(x log2 e) with log2 e folded into the caller's multiply, five FMAs
// instead of FastExp's range reduction in two steps and six.
__attribute__((always_inline)) inline float FastExp2(float t) {
  using namespace exp_constants;
  t = t > kMinExp2Argument ? t : kMinExp2Argument;
  t = t < kMaxExp2Argument ? t : kMaxExp2Argument;
  const float k = (t + kRoundingShift) - kRoundingShift;
  const float f = t - k;
  const float p = ((((kExp2F5 * f + kExp2F4) * f + kExp2F3) * f + kExp2F2) * f + kExp2F1) * f + kExp2F0;
  return TimesPowerOfTwo(p, k);
}

// 2^t for results stored as bfloat16 (8-bit mantissa, relative rounding
// 2^-9): t = k + f with k integral, a degree-3 polynomial in f (relative
// error 7.5e-5). exp(x) = 2^(x log2 e): callers fold log2 e into the
// multiply that forms t, so the exponential costs 3 FMAs, a rounding and a
// scaling.
__attribute__((always_inline)) inline float FastExp2ForBfloat16(float t) {
  using namespace exp_constants;
  t = t > kMinExp2Argument ? t : kMinExp2Argument;  // ternaries: they inline into the vector loop
  t = t < kMaxExp2Argument ? t : kMaxExp2Argument;
  const float k = (t + kRoundingShift) - kRoundingShift;
  const float f = t - k;
  const float p = ((kExp2C3 * f + kExp2C2) * f + kExp2C1) * f + kExp2C0;
  return TimesPowerOfTwo(p, k);
}

// GELU(x) = x * Phi(x), Phi the standard normal CDF, through erfc by
// Abramowitz & Stegun 7.1.26 (absolute error <= 1.5e-7; erfc, not 1 + erf,
// so large negative x keep their small values rather than cancelling to 0).
__attribute__((always_inline)) inline float FastGelu(float x) {
  constexpr float kInverseSqrt2 = 0.70710678f, kP = 0.3275911f;
  constexpr float kA1 = 0.254829592f, kA2 = -0.284496736f, kA3 = 1.421413741f, kA4 = -1.453152027f, kA5 = 1.061405429f;
  const float z = __builtin_fabsf(x) * kInverseSqrt2;
  const float t = 1.0f / (1.0f + kP * z);
  const float half_erfc = 0.5f * t * (kA1 + t * (kA2 + t * (kA3 + t * (kA4 + t * kA5)))) * FastExp(-z * z);
  // Phi(x) = 1 - erfc(|x|/sqrt 2)/2 for x >= 0, erfc(|x|/sqrt 2)/2 below: branch-free, so loops vectorise.
  return x * (0.5f + __builtin_copysignf(0.5f - half_erfc, x));
}

// bfloat16 <-> float by bits: a bfloat16 is the upper half of a float.
__attribute__((always_inline)) inline float Bfloat16ToFloat(uint16_t bits) {
  return __builtin_bit_cast(float, static_cast<uint32_t>(bits) << 16);
}

// Round to nearest even, as torch's conversion (inputs here are finite).
__attribute__((always_inline)) inline uint16_t FloatToBfloat16(float value) {
  const uint32_t bits = __builtin_bit_cast(uint32_t, value);
  return static_cast<uint16_t>((bits + 0x7FFFu + ((bits >> 16) & 1u)) >> 16);
}

}  // namespace sceneglue
