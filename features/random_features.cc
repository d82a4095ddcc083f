#include "features/random_features.h"

#include <cmath>
#include <vector>

namespace sceneglue {

ImageFeatures RandomImageFeatures(int num_keypoints, int width, int height, int dim, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> x(0.f, width - 1.f), y(0.f, height - 1.f), unit(0.f, 1.f);
  ImageFeatures f;
  f.width = width;
  f.height = height;
  f.descriptor_dim = dim;
  std::vector<float> d(dim);
  for (int k = 0; k < num_keypoints; ++k) {
    f.keypoints.push_back(x(rng));
    f.keypoints.push_back(y(rng));
    f.scores.push_back(unit(rng));
    double norm = 0;
    for (float& v : d) {
      v = unit(rng);
      norm += v * v;
    }
    for (float v : d) f.descriptors.push_back(static_cast<float>(v / std::sqrt(norm)));
  }
  return f;
}

}  // namespace sceneglue
