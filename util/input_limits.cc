#include "util/input_limits.h"

#include <atomic>

#include "util/error.h"

namespace sceneglue {
namespace {

std::atomic<int64_t> max_image_pixels{InputLimits{}.max_image_pixels};
std::atomic<int64_t> max_dataset_bytes{InputLimits{}.max_dataset_bytes};

}  // namespace

void InputLimits::Check() const {
  SG_CHECK(max_image_pixels > 0, "--max-image-pixels must be > 0, got ", max_image_pixels);
  SG_CHECK(max_dataset_bytes > 0, "--max-dataset-bytes must be > 0, got ", max_dataset_bytes);
}

InputLimits GetInputLimits() { return {max_image_pixels.load(), max_dataset_bytes.load()}; }

void SetInputLimits(const InputLimits& limits) {
  limits.Check();
  max_image_pixels = limits.max_image_pixels;
  max_dataset_bytes = limits.max_dataset_bytes;
}

}  // namespace sceneglue
