// Image dimensions from the file header, read before decoding, so that an
// image too large for memory (or a decompression bomb: a tiny PNG declaring
// 20,000 x 20,000 pixels) is refused with its name instead of allocating.
#pragma once

#include <optional>
#include <string>

namespace sceneglue {

struct ImageHeaderSize {
  int64_t width = 0, height = 0;
};

// PNG (IHDR) and JPEG (the first SOFn marker); nullopt for other formats or
// a header this reader does not understand (the decoder then decides).
std::optional<ImageHeaderSize> ReadImageHeaderSize(const std::string& path);

// Throws Error naming the file when the header declares more pixels than
// GetInputLimits().max_image_pixels.
void CheckImageSizeLimit(const std::string& path, int64_t width, int64_t height);

}  // namespace sceneglue
