// Labelled real pairs written as a pair-cache file (the tensors the trainer's
// pair cache holds, training/pair_cache.h), so a run mixes them with
// homography and rendered pairs without regenerating anything. Torch-free.
//
// Keypoints are stored in the canonical training frame (width x height): an
// image of size W x H whose orientation differs from the frame's is first
// turned a quarter (portrait photos), then mapped by
// k' = (k - (W/2, H/2)) * s + (width/2, height/2), s = min(width/W, height/H).
// For images at least as wide as the frame (4:3 and wider) s is
// max(width, height) / max(W, H), so the network's keypoint normalisation
// (centre and long side) gives exactly what it gives for the image at its own
// size; squarer images are shrunk to fit.
#pragma once

#include <string>
#include <vector>

#include "features/image_features.h"
#include "training/real_pair_labels.h"

namespace sceneglue {

// The tensors of a pair-cache file, in file order.
const std::vector<std::string>& PairCacheFieldNames();

struct RealPairCacheEntry {
  const RealPairLabels* labels = nullptr;
  const ImageFeatures* features0 = nullptr;
  const ImageFeatures* features1 = nullptr;
};

// Writes atomically. `signature` identifies the source (model, features,
// options) in the file's metadata; `width` x `height` is the canonical frame.
void WriteRealPairCache(const std::string& path, const std::vector<RealPairCacheEntry>& entries, int width, int height,
                        const std::string& signature);

// k' of the header comment, for one keypoint.
void ToCanonicalFrame(float x, float y, int image_width, int image_height, int width, int height, float* out_x,
                      float* out_y);

}  // namespace sceneglue
