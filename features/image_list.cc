#include "features/image_list.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "util/error.h"

namespace sceneglue {
namespace fs = std::filesystem;

bool IsImageFile(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* known : {".jpg", ".jpeg", ".png", ".ppm", ".pgm", ".bmp", ".tif", ".tiff"}) {
    if (ext == known) return true;
  }
  return false;
}

std::vector<std::string> ListImages(const std::string& root) {
  SG_CHECK(fs::is_directory(root), root, ": image folder not found");
  std::vector<std::string> images;
  for (const auto& entry : fs::recursive_directory_iterator(root, fs::directory_options::follow_directory_symlink)) {
    if (entry.is_regular_file() && IsImageFile(entry.path().string())) {
      images.push_back(fs::relative(entry.path(), root).generic_string());
    }
  }
  std::sort(images.begin(), images.end());
  return images;
}

std::vector<std::string> ReadImageList(const std::string& path) {
  std::ifstream in(path);
  SG_CHECK(in.is_open(), path, ": cannot open the image list");
  std::vector<std::string> images;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos || line[begin] == '#') continue;
    const size_t end = line.find_last_not_of(" \t\r");
    const std::string name = line.substr(begin, end - begin + 1);
    SG_CHECK(name.find(' ') == std::string::npos, path, ":", number, ": image names cannot contain spaces ('", name,
             "')");
    images.push_back(name);
  }
  return images;
}

}  // namespace sceneglue
