// Random RootSIFT-like features (keypoints uniform in the image, non-negative
// unit descriptors) for benchmarks and tools that time pipelines without images.
#pragma once

#include <random>

#include "features/image_features.h"

namespace sceneglue {

// Draws per keypoint: x, y, score, then the descriptor's `dim` values.
ImageFeatures RandomImageFeatures(int num_keypoints, int width, int height, int dim, std::mt19937_64& rng);

}  // namespace sceneglue
