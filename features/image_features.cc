#include "features/image_features.h"

#include "util/error.h"

namespace sceneglue {

void ImageFeatures::Check(const std::string& what) const {
  const size_t n = scores.size();
  SG_CHECK(keypoints.size() == 2 * n, what, ": ", keypoints.size() / 2, " keypoints but ", n, " scores");
  SG_CHECK(scales.empty() || scales.size() == n, what, ": ", scales.size(), " scales for ", n, " keypoints");
  SG_CHECK(orientations.empty() || orientations.size() == n, what, ": ", orientations.size(), " orientations for ", n,
           " keypoints");
  SG_CHECK(descriptor_dim > 0 || n == 0, what, ": descriptor_dim must be > 0");
  SG_CHECK(descriptors.size() == n * static_cast<size_t>(descriptor_dim), what, ": descriptors hold ",
           descriptors.size(), " values, expected ", n, " x ", descriptor_dim);
  SG_CHECK(width > 0 && height > 0, what, ": image size ", width, "x", height, " is not positive");
}

size_t PairMatches::NumMatches() const {
  size_t count = 0;
  for (int32_t m : matches0) count += m >= 0;
  return count;
}

}  // namespace sceneglue
