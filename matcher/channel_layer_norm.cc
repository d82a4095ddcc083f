#include "matcher/channel_layer_norm.h"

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
SG_LAYER_NORM_CLONES void NormalizeRowGelu(const T* row, float a, T* out, const float* mean, const float* rstd, float g,
                                           float b, int64_t width) {
  float values[kTokenBlock];
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) values[j] = FastGelu((Load(row + j) + a - mean[j]) * rstd[j] * g + b);
#pragma omp simd
  for (int64_t j = 0; j < width; ++j) Store(out + j, values[j]);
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
        NormalizeRowGelu(row, bias(c), row_out, mean, rstd, gamma[c], beta[c], width);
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
