// Limits on sizes taken from input files (image headers, HDF5 dataset
// shapes), so a small hostile or corrupt file cannot ask for gigabytes or
// hours. Process-wide, like OpenCV's own image-size limit: the CLI sets them
// once from `--max-image-pixels` / `--max-dataset-bytes`, before any input is
// read. Large panoramas are legitimate: raise the limit, don't remove it.
#pragma once

#include <cstdint>

namespace sceneglue {

struct InputLimits {
  // 16,384 x 8,192: a large stitched panorama. Decoding takes ~3 bytes per
  // pixel in colour, so the default caps an image read at ~400 MB.
  int64_t max_image_pixels = int64_t{1} << 27;
  // Per HDF5 dataset read into memory (features of 8,192 keypoints take 4 MB).
  int64_t max_dataset_bytes = int64_t{1} << 31;

  void Check() const;
};

InputLimits GetInputLimits();
// Checks and installs new limits (call before reading inputs).
void SetInputLimits(const InputLimits& limits);

}  // namespace sceneglue
