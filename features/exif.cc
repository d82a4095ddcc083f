#include "features/exif.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <vector>

namespace sceneglue {
namespace {

// EXIF lives in the first segments; 256 KiB covers it with embedded thumbnails.
constexpr size_t kMaxHeaderBytes = 256 * 1024;
constexpr double kFullFrameWidthMm = 36.0;

constexpr uint16_t kExifIfdPointer = 0x8769;
constexpr uint16_t kFocalLength = 0x920A;
constexpr uint16_t kFocalLength35mm = 0xA405;
constexpr uint16_t kPixelXDimension = 0xA002;
constexpr uint16_t kFocalPlaneXResolution = 0xA20E;
constexpr uint16_t kFocalPlaneResolutionUnit = 0xA210;

// Bounds-checked reads in the TIFF block's byte order.
class Tiff {
 public:
  Tiff(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool Init() {
    if (size_ < 8) return false;
    if (data_[0] == 'I' && data_[1] == 'I')
      little_ = true;
    else if (data_[0] == 'M' && data_[1] == 'M')
      little_ = false;
    else
      return false;
    uint16_t magic = 0;
    return U16(2, &magic) && magic == 42;
  }
  bool U16(size_t at, uint16_t* v) const {
    if (at + 2 > size_) return false;
    *v = little_ ? data_[at] | data_[at + 1] << 8 : data_[at] << 8 | data_[at + 1];
    return true;
  }
  bool U32(size_t at, uint32_t* v) const {
    if (at + 4 > size_) return false;
    const uint8_t* p = data_ + at;
    *v = little_ ? p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24
                 : static_cast<uint32_t>(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
    return true;
  }
  // Value of an IFD entry as a number: SHORT / LONG inline, RATIONAL at its offset.
  bool Find(uint32_t ifd, uint16_t wanted, double* value) const {
    uint16_t count = 0;
    if (!U16(ifd, &count)) return false;
    for (uint16_t i = 0; i < count; ++i) {
      const size_t entry = ifd + 2 + 12 * static_cast<size_t>(i);
      uint16_t tag = 0, type = 0;
      if (!U16(entry, &tag) || !U16(entry + 2, &type)) return false;
      if (tag != wanted) continue;
      if (type == 3) {  // SHORT
        uint16_t v = 0;
        if (!U16(entry + 8, &v)) return false;
        *value = v;
        return true;
      }
      if (type == 4) {  // LONG
        uint32_t v = 0;
        if (!U32(entry + 8, &v)) return false;
        *value = v;
        return true;
      }
      if (type == 5) {  // RATIONAL
        uint32_t offset = 0, num = 0, den = 0;
        if (!U32(entry + 8, &offset) || !U32(offset, &num) || !U32(offset + 4, &den) || den == 0) return false;
        *value = static_cast<double>(num) / den;
        return true;
      }
      return false;
    }
    return false;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  bool little_ = true;
};

// The TIFF block of the JPEG's Exif APP1 segment, or empty.
std::vector<uint8_t> ExifBlock(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::vector<uint8_t> bytes(kMaxHeaderBytes);
  file.read(reinterpret_cast<char*>(bytes.data()), bytes.size());
  bytes.resize(static_cast<size_t>(file.gcount()));
  if (bytes.size() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) return {};
  size_t at = 2;
  while (at + 4 <= bytes.size() && bytes[at] == 0xFF) {
    const uint8_t marker = bytes[at + 1];
    const size_t length = bytes[at + 2] << 8 | bytes[at + 3];
    if (marker == 0xDA || length < 2) break;  // start of scan: no more metadata
    const size_t begin = at + 4, end = at + 2 + length;
    if (end > bytes.size()) break;
    if (marker == 0xE1 && end - begin > 6 && std::equal(bytes.begin() + begin, bytes.begin() + begin + 6, "Exif\0\0")) {
      return std::vector<uint8_t>(bytes.begin() + begin + 6, bytes.begin() + end);
    }
    at = end;
  }
  return {};
}

}  // namespace

std::optional<ExifFocal> ReadExifFocalLength(const std::string& path, int width, int height) {
  const std::vector<uint8_t> block = ExifBlock(path);
  Tiff tiff(block.data(), block.size());
  if (block.empty() || !tiff.Init()) return std::nullopt;
  uint32_t ifd0 = 0;
  double exif_ifd = 0;
  if (!tiff.U32(4, &ifd0) || !tiff.Find(ifd0, kExifIfdPointer, &exif_ifd)) return std::nullopt;
  const uint32_t exif = static_cast<uint32_t>(exif_ifd);
  const double max_side = std::max(width, height);
  double f35 = 0;
  if (tiff.Find(exif, kFocalLength35mm, &f35) && f35 > 0) {
    return ExifFocal{f35 / kFullFrameWidthMm * max_side, "FocalLengthIn35mmFilm"};
  }
  double focal_mm = 0, resolution = 0, unit = 2, pixel_x = 0;
  if (tiff.Find(exif, kFocalLength, &focal_mm) && focal_mm > 0 &&
      tiff.Find(exif, kFocalPlaneXResolution, &resolution) && resolution > 0) {
    tiff.Find(exif, kFocalPlaneResolutionUnit, &unit);
    const double mm_per_unit = unit == 3 ? 10.0 : unit == 4 ? 1.0 : 25.4;  // 2 = inch (default), 3 = cm, 4 = mm
    double pixels_per_mm = resolution / mm_per_unit;
    // The resolution refers to the sensor's full width; rescale to this image.
    if (tiff.Find(exif, kPixelXDimension, &pixel_x) && pixel_x > 0) pixels_per_mm *= width / pixel_x;
    return ExifFocal{focal_mm * pixels_per_mm, "FocalLength+FocalPlaneXResolution"};
  }
  return std::nullopt;
}

}  // namespace sceneglue
