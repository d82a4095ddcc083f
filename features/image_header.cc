#include "features/image_header.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "util/error.h"
#include "util/input_limits.h"

namespace sceneglue {
namespace {

constexpr int kMaxJpegSegments = 1000;  // real files have tens before the frame header

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint32_t BigEndian16(const unsigned char* p) { return (uint32_t{p[0]} << 8) | p[1]; }

// Signature (8), IHDR chunk: length (4), "IHDR", width (4), height (4).
std::optional<ImageHeaderSize> PngSize(const unsigned char* b) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(b, kSignature, 8) != 0 || std::memcmp(b + 12, "IHDR", 4) != 0) return std::nullopt;
  return ImageHeaderSize{BigEndian32(b + 16), BigEndian32(b + 20)};
}

// Walks the JPEG's marker segments by their lengths (a few small reads, not
// the file: EXIF and ICC segments before the frame header can be large).
std::optional<ImageHeaderSize> JpegSize(std::ifstream& file) {
  unsigned char b[9];
  file.seekg(2);  // after SOI
  for (int segment = 0; segment < kMaxJpegSegments; ++segment) {
    if (!file.read(reinterpret_cast<char*>(b), 2) || b[0] != 0xFF) return std::nullopt;
    const unsigned char marker = b[1];
    if (marker == 0xFF || marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      if (marker == 0xFF) file.seekg(-1, std::ios::cur);  // fill byte: the next byte starts a marker
      continue;
    }
    if (!file.read(reinterpret_cast<char*>(b), 2)) return std::nullopt;
    const uint32_t length = BigEndian16(b);
    const bool start_of_frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (start_of_frame) {
      if (!file.read(reinterpret_cast<char*>(b), 5)) return std::nullopt;  // precision, height, width
      return ImageHeaderSize{BigEndian16(b + 3), BigEndian16(b + 1)};
    }
    if (marker == 0xDA || length < 2) return std::nullopt;  // scan data before any frame header
    file.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

}  // namespace

std::optional<ImageHeaderSize> ReadImageHeaderSize(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  unsigned char head[24];
  if (!file.read(reinterpret_cast<char*>(head), 2)) return std::nullopt;
  if (head[0] == 0xFF && head[1] == 0xD8) return JpegSize(file);
  if (!file.read(reinterpret_cast<char*>(head + 2), 22)) return std::nullopt;
  return PngSize(head);
}

void CheckImageSizeLimit(const std::string& path, int64_t width, int64_t height) {
  const int64_t limit = GetInputLimits().max_image_pixels;
  SG_CHECK(width > 0 && height > 0, path, ": the image header declares ", width, "x", height, " pixels");
  SG_CHECK(width <= limit / height, path, ": ", width, "x", height, " = ", width * height,
           " pixels is above the limit of ", limit, " (raise it with --max-image-pixels)");
}

}  // namespace sceneglue
