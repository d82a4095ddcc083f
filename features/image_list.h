// Listing the images of a folder tree, or reading an explicit image list.
#pragma once

#include <string>
#include <vector>

namespace sceneglue {

// True for jpg, jpeg, png, ppm, pgm, bmp, tif, tiff (any case).
bool IsImageFile(const std::string& path);

// Image paths under `root`, relative to it, '/'-separated, sorted; recursive.
std::vector<std::string> ListImages(const std::string& root);

// One relative image path per line; blank lines and '#' comments skipped.
// Errors name the file and line.
std::vector<std::string> ReadImageList(const std::string& path);

}  // namespace sceneglue
