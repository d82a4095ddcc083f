// The focal-length prior COLMAP takes from EXIF, read from a JPEG's APP1
// segment without a library: FocalLengthIn35mmFilm (0xA405) gives
// f_px = f35 / 36 mm * max(W, H); else FocalLength (0x920A) with the
// focal-plane resolution (0xA20E / 0xA210) when the camera wrote them.
#pragma once

#include <optional>
#include <string>

namespace sceneglue {

struct ExifFocal {
  double focal_length_px = 0;
  std::string source;  // "FocalLengthIn35mmFilm" or "FocalLength+FocalPlaneXResolution"
};

// nullopt when the file has no usable EXIF (not a JPEG, no APP1, missing or
// malformed tags): callers fall back to COLMAP's default focal length.
std::optional<ExifFocal> ReadExifFocalLength(const std::string& path, int width, int height);

}  // namespace sceneglue
