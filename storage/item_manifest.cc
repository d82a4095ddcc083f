#include "storage/item_manifest.h"

#include <filesystem>
#include <fstream>

#include "storage/h5_file.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
constexpr const char* kHeader = "# sceneglue items of a file of ";  // + "<bytes> bytes"

std::string ManifestPath(const std::string& h5_path) { return h5_path + ".items"; }

}  // namespace

void WriteItemManifest(const std::string& h5_path, const std::vector<std::string>& items) {
  std::string text = kHeader + std::to_string(fs::file_size(h5_path)) + " bytes\n";
  for (const std::string& item : items) {
    SG_CHECK(item.find('\n') == std::string::npos, h5_path, ": item name with a newline cannot be listed");
    text += item;
    text += '\n';
  }
  WriteTextFileAtomically(ManifestPath(h5_path), text);
}

std::optional<std::vector<std::string>> ReadItemManifest(const std::string& h5_path) {
  std::ifstream in(ManifestPath(h5_path));
  if (!in || !fs::exists(h5_path)) return std::nullopt;
  std::string line;
  if (!std::getline(in, line) || line != kHeader + std::to_string(fs::file_size(h5_path)) + " bytes") {
    return std::nullopt;
  }
  std::vector<std::string> items;
  while (std::getline(in, line)) items.push_back(line);
  return items;
}

std::vector<std::string> ListItems(const std::string& h5_path, const std::string& marker) {
  if (auto items = ReadItemManifest(h5_path)) return std::move(*items);
  return H5File(h5_path, H5Mode::kReadOnly).GroupsContaining(marker);
}

}  // namespace sceneglue
