// LayerNorm over the channels of the network's [C x N] token columns
// ([B x C x N] layout, one batch item), without transposing to [N x C] and
// back: statistics per token in float32, two passes (mean, then variance of
// the centred values) over blocks of tokens that stay in L2, then the
// normalised, scaled output in the input's storage type. Kernels compiled for
// AVX-512, AVX2 and plain x86-64, picked at run time. Torch-free.
#pragma once

#include <cstdint>

namespace sceneglue {

// What the fast engine folds into the normalisation: the bias of the map
// before it (added to x per channel, in float32) and the GELU after it.
struct ChannelLayerNormFusion {
  const float* input_bias = nullptr;  // [channels], or none
  bool gelu = false;                  // out = GELU(LayerNorm(x + input_bias))
};

// x, out: channels x tokens row-major (out may be x). gamma, beta: channels.
void ChannelLayerNorm(const float* x, float* out, int64_t channels, int64_t tokens, const float* gamma,
                      const float* beta, float eps, int num_threads, ChannelLayerNormFusion fusion = {});
// bfloat16 storage (uint16_t bit patterns, as torch's BFloat16).
void ChannelLayerNorm(const uint16_t* x, uint16_t* out, int64_t channels, int64_t tokens, const float* gamma,
                      const float* beta, float eps, int num_threads, ChannelLayerNormFusion fusion = {});

}  // namespace sceneglue
