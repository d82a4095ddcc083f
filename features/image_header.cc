#include "features/image_header.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "util/error.h"
#include "util/input_limits.h"

namespace sceneglue {
namespace {

constexpr size_t kJpegScanBytes = 1 << 20;  // SOF follows the EXIF/ICC segments, within the first MB in practice

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint32_t BigEndian16(const unsigned char* p) { return (uint32_t{p[0]} << 8) | p[1]; }

std::optional<ImageHeaderSize> PngSize(const std::vector<unsigned char>& b) {
  // Signature (8), IHDR chunk: length (4), "IHDR", width (4), height (4).
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 24 || std::memcmp(b.data(), kSignature, 8) != 0 || std::memcmp(b.data() + 12, "IHDR", 4) != 0) {
    return std::nullopt;
  }
  return ImageHeaderSize{BigEndian32(b.data() + 16), BigEndian32(b.data() + 20)};
}

std::optional<ImageHeaderSize> JpegSize(const std::vector<unsigned char>& b) {
  if (b.size() < 4 || b[0] != 0xFF || b[1] != 0xD8) return std::nullopt;
  size_t pos = 2;
  while (pos + 4 <= b.size()) {
    if (b[pos] != 0xFF) return std::nullopt;
    const unsigned char marker = b[pos + 1];
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {  // no length field
      pos += 2;
      continue;
    }
    const uint32_t length = BigEndian16(b.data() + pos + 2);
    const bool start_of_frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (start_of_frame) {
      if (pos + 9 > b.size()) return std::nullopt;
      return ImageHeaderSize{BigEndian16(b.data() + pos + 7), BigEndian16(b.data() + pos + 5)};
    }
    if (marker == 0xDA || length < 2) return std::nullopt;  // scan data before any frame header
    pos += 2 + length;
  }
  return std::nullopt;
}

}  // namespace

std::optional<ImageHeaderSize> ReadImageHeaderSize(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::vector<unsigned char> bytes(kJpegScanBytes);
  file.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<size_t>(file.gcount()));
  if (auto png = PngSize(bytes)) return png;
  return JpegSize(bytes);
}

void CheckImageSizeLimit(const std::string& path, int64_t width, int64_t height) {
  const int64_t limit = GetInputLimits().max_image_pixels;
  SG_CHECK(width > 0 && height > 0, path, ": the image header declares ", width, "x", height, " pixels");
  SG_CHECK(width <= limit / height, path, ": ", width, "x", height, " = ", width * height,
           " pixels is above the limit of ", limit, " (raise it with --max-image-pixels)");
}

}  // namespace sceneglue
