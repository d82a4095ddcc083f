// Procedurally generated textured images: deterministic for a seed, rich in
// corners and blobs so that local features find many repeatable points.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace sceneglue {

struct TexturedSceneOptions {
  int width = 640;
  int height = 480;
  int num_shapes = 220;      // ellipses, rectangles, polygons and lines drawn over the background
  int background_cells = 6;  // low-frequency background: a cells x cells noise grid, upsampled
  double blur_sigma = 0.8;   // light anti-aliasing blur, pixels

  void Check() const;
};

// 8-bit grayscale image [height x width].
cv::Mat RenderTexturedScene(const TexturedSceneOptions& options, uint64_t seed);

}  // namespace sceneglue
