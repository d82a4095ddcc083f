#include "matcher/channel_layer_norm.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "matcher/fast_math.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Tokens per task: 512 channels x 256 tokens of bf16 are 256 KB, in L2 for the three passes.
constexpr int64_t kTokenBlock = 256;

#define SG_LAYER_NORM_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

inline float Load(const float* p) { return *p; }
inline float Load(const uint16_t* p) { return Bfloat16ToFloat(*p); }
inline void Store(float* p, float v) { *p = v; }
inline void Store(uint16_t* p, float v) { *p = FloatToBfloat16(v); }

// The channel's input bias `a` (0 without one) is added to every value read.
// acc[j] += row[j] + a (pass 1) over one block of `width` tokens.
template <typename T>
SG_LAYER_NORM_CLONES void AccumulateRow(const T* row, float a, float* acc, int64_t width) {
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) acc[j] += Load(row + j) + a;
}

// acc[j] += (row[j] + a - mean[j])^2 (pass 2).
template <typename T>
SG_LAYER_NORM_CLONES void AccumulateSquares(const T* row, float a, const float* mean, float* acc, int64_t width) {
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) {
    const float d = Load(row + j) + a - mean[j];
    acc[j] += d * d;
  }
}

// out[j] = (row[j] + a - mean[j]) * rstd[j] * g + b, or its GELU (pass 3).
template <typename T>
SG_LAYER_NORM_CLONES void NormalizeRow(const T* row, float a, T* out, const float* mean, const float* rstd, float g,
                                       float b, int64_t width) {
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) Store(out + j, (Load(row + j) + a - mean[j]) * rstd[j] * g + b);
}
// The same through GELU, via a float row in L1 (GCC does not vectorise the
// GELU and the bfloat16 store in one loop).
template <typename T>
SG_LAYER_NORM_CLONES void NormalizeRowGelu(const T* row, float a, T* out, const float* mean, const float* rstd,
                                           float g, float b, int64_t width) {
  float values[kTokenBlock];
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) values[j] = FastGelu((Load(row + j) + a - mean[j]) * rstd[j] * g + b);
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) Store(out + j, values[j]);
}

// The GELU row for bfloat16 outputs on AVX-512 (BW, VL): its 8-bit mantissa
// needs ~3e-3 relative, so the reciprocal of A&S 7.1.26 is rcp14 with one
// Newton step (relative 1e-7, no division) and e^{-z^2} the degree-3 2^t of
// the softmax (7.5e-5, FastExp2ForBfloat16); rounding to nearest even by
// bits, as FloatToBfloat16. 16 tokens per step, the tail masked.
#define SG_LAYER_NORM_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl")))

SG_LAYER_NORM_AVX512 inline __m512 GeluForBfloat16x16(__m512 x) {
  using namespace exp_constants;
  constexpr float kInverseSqrt2 = 0.70710678f, kP = 0.3275911f;
  constexpr float kA1 = 0.254829592f, kA2 = -0.284496736f, kA3 = 1.421413741f, kA4 = -1.453152027f,
                  kA5 = 1.061405429f;
  const __m512 z = _mm512_mul_ps(_mm512_abs_ps(x), _mm512_set1_ps(kInverseSqrt2));
  const __m512 d = _mm512_fmadd_ps(z, _mm512_set1_ps(kP), _mm512_set1_ps(1.0f));
  __m512 t = _mm512_rcp14_ps(d);
  t = _mm512_mul_ps(t, _mm512_fnmadd_ps(d, t, _mm512_set1_ps(2.0f)));  // Newton: t (2 - d t)
  __m512 poly = _mm512_fmadd_ps(t, _mm512_set1_ps(kA5), _mm512_set1_ps(kA4));
  poly = _mm512_fmadd_ps(poly, t, _mm512_set1_ps(kA3));
  poly = _mm512_fmadd_ps(poly, t, _mm512_set1_ps(kA2));
  poly = _mm512_fmadd_ps(poly, t, _mm512_set1_ps(kA1));
  poly = _mm512_mul_ps(poly, t);
  // e^{-z^2} = 2^{-z^2 log2 e}, clamped where it underflows (erfc is 0 there).
  __m512 e = _mm512_max_ps(_mm512_mul_ps(_mm512_mul_ps(z, z), _mm512_set1_ps(-kLog2e)),
                           _mm512_set1_ps(kMinExp2Argument));
  const __m512 k = _mm512_roundscale_ps(e, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512 f = _mm512_sub_ps(e, k);
  __m512 p = _mm512_fmadd_ps(_mm512_set1_ps(kExp2C3), f, _mm512_set1_ps(kExp2C2));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(kExp2C1));
  p = _mm512_fmadd_ps(p, f, _mm512_set1_ps(kExp2C0));
  e = _mm512_scalef_ps(p, k);
  const __m512 half_erfc = _mm512_mul_ps(_mm512_mul_ps(poly, e), _mm512_set1_ps(0.5f));
  // Phi(x) = 0.5 + copysign(0.5 - erfc/2, x).
  const __m512 magnitude = _mm512_sub_ps(_mm512_set1_ps(0.5f), half_erfc);
  const __m512i sign = _mm512_and_si512(_mm512_castps_si512(x), _mm512_set1_epi32(static_cast<int32_t>(0x80000000u)));
  const __m512 phi =
      _mm512_add_ps(_mm512_set1_ps(0.5f), _mm512_castsi512_ps(_mm512_or_si512(_mm512_castps_si512(magnitude), sign)));
  return _mm512_mul_ps(x, phi);
}

SG_LAYER_NORM_AVX512 void NormalizeRowGeluAvx512(const uint16_t* row, float a, uint16_t* out, const float* mean,
                                                 const float* rstd, float g, float b, int64_t width) {
  const __m512 bias = _mm512_set1_ps(a), gain = _mm512_set1_ps(g), offset = _mm512_set1_ps(b);
  for (int64_t j = 0; j < width; j += 16) {
    const __mmask16 lanes = width - j >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << (width - j)) - 1u);
    const __m512 x = _mm512_castsi512_ps(
        _mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lanes, row + j)), 16));
    const __m512 centred = _mm512_sub_ps(_mm512_add_ps(x, bias), _mm512_maskz_loadu_ps(lanes, mean + j));
    const __m512 normalised =
        _mm512_fmadd_ps(_mm512_mul_ps(centred, _mm512_maskz_loadu_ps(lanes, rstd + j)), gain, offset);
    const __m512i bits = _mm512_castps_si512(GeluForBfloat16x16(normalised));
    // Round to nearest even: bits + 0x7FFF + (bit 16), then the upper halves.
    const __m512i rounded = _mm512_add_epi32(
        bits, _mm512_add_epi32(_mm512_set1_epi32(0x7FFF), _mm512_and_si512(_mm512_srli_epi32(bits, 16),
                                                                            _mm512_set1_epi32(1))));
    _mm256_mask_storeu_epi16(out + j, lanes, _mm512_cvtepi32_epi16(_mm512_srli_epi32(rounded, 16)));
  }
}

bool CpuHasAvx512Bw() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl");
  return has;
}

inline void NormalizeRowGeluDispatch(const float* row, float a, float* out, const float* mean, const float* rstd,
                                     float g, float b, int64_t width) {
  NormalizeRowGelu(row, a, out, mean, rstd, g, b, width);
}
inline void NormalizeRowGeluDispatch(const uint16_t* row, float a, uint16_t* out, const float* mean,
                                     const float* rstd, float g, float b, int64_t width) {
  if (CpuHasAvx512Bw()) {
    NormalizeRowGeluAvx512(row, a, out, mean, rstd, g, b, width);
  } else {
    NormalizeRowGelu(row, a, out, mean, rstd, g, b, width);
  }
}

template <typename T>
void LayerNormColumns(const T* x, T* out, int64_t channels, int64_t tokens, const float* gamma, const float* beta,
                      float eps, int num_threads, ChannelLayerNormFusion fusion) {
  SG_CHECK(x != nullptr && out != nullptr && gamma != nullptr && beta != nullptr && channels > 0 && tokens >= 0,
           "channel layer norm: bad input ", channels, " x ", tokens);
  SG_CHECK(eps > 0.0f && num_threads >= 1, "channel layer norm: eps ", eps, " threads ", num_threads);
  const int64_t blocks = (tokens + kTokenBlock - 1) / kTokenBlock;
  const float inverse_channels = 1.0f / static_cast<float>(channels);
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (int64_t block = 0; block < blocks; ++block) {
    const int64_t begin = block * kTokenBlock, width = std::min(kTokenBlock, tokens - begin);
    float mean[kTokenBlock] = {}, rstd[kTokenBlock] = {};
    const auto bias = [&fusion](int64_t c) { return fusion.input_bias != nullptr ? fusion.input_bias[c] : 0.0f; };
    for (int64_t c = 0; c < channels; ++c) AccumulateRow(x + c * tokens + begin, bias(c), mean, width);
    for (int64_t j = 0; j < width; ++j) mean[j] *= inverse_channels;
    for (int64_t c = 0; c < channels; ++c) AccumulateSquares(x + c * tokens + begin, bias(c), mean, rstd, width);
    for (int64_t j = 0; j < width; ++j) rstd[j] = 1.0f / std::sqrt(rstd[j] * inverse_channels + eps);
    for (int64_t c = 0; c < channels; ++c) {
      const T* row = x + c * tokens + begin;
      T* row_out = out + c * tokens + begin;
      if (fusion.gelu) {
        NormalizeRowGeluDispatch(row, bias(c), row_out, mean, rstd, gamma[c], beta[c], width);
      } else {
        NormalizeRow(row, bias(c), row_out, mean, rstd, gamma[c], beta[c], width);
      }
    }
  }
}

}  // namespace

void ChannelLayerNorm(const float* x, float* out, int64_t channels, int64_t tokens, const float* gamma,
                      const float* beta, float eps, int num_threads, ChannelLayerNormFusion fusion) {
  LayerNormColumns(x, out, channels, tokens, gamma, beta, eps, num_threads, fusion);
}

void ChannelLayerNorm(const uint16_t* x, uint16_t* out, int64_t channels, int64_t tokens, const float* gamma,
                      const float* beta, float eps, int num_threads, ChannelLayerNormFusion fusion) {
  LayerNormColumns(x, out, channels, tokens, gamma, beta, eps, num_threads, fusion);
}

}  // namespace sceneglue
