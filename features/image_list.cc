#include "features/image_list.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>

#include "util/error.h"
#include "util/text_lines.h"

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
  // Names are the paths as reached from `root`, through symbolic links (HLoc
  // datasets are often linked folders: pair lists use the link names). A
  // folder reached twice (a symlink loop) is not entered again.
  std::set<fs::path> visited = {fs::canonical(root)};
  fs::path base = fs::path(root).lexically_normal();
  if (!base.has_filename()) base = base.parent_path();  // "images/" -> "images"
  std::error_code error;
  fs::recursive_directory_iterator it(root, fs::directory_options::follow_directory_symlink, error);
  SG_CHECK(!error, root, ": cannot list the folder (", error.message(), ")");
  for (; it != fs::recursive_directory_iterator(); it.increment(error)) {
    SG_CHECK(!error, root, ": cannot list ", it->path().string(), " (", error.message(), ")");
    const fs::directory_entry& entry = *it;
    std::error_code status_error;
    if (entry.is_directory(status_error)) {
      const fs::path canonical = fs::canonical(entry.path(), status_error);
      if (status_error || !visited.insert(canonical).second) it.disable_recursion_pending();
      continue;
    }
    if (entry.is_regular_file(status_error) && IsImageFile(entry.path().string())) {
      images.push_back(entry.path().lexically_normal().lexically_relative(base).generic_string());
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
    if (number == 1) StripByteOrderMark(line);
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
