#include "util/file_utils.h"

#include <filesystem>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "util/error.h"

namespace sceneglue {

std::vector<uint8_t> ReadFileBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  SG_CHECK(file.is_open(), path, ": cannot open for reading (", std::strerror(errno), ")");
  const std::streamsize size = file.tellg();
  SG_CHECK(size >= 0, path, ": cannot determine the file size");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  file.seekg(0);
  if (size > 0) {
    file.read(reinterpret_cast<char*>(bytes.data()), size);
    SG_CHECK(file.gcount() == size, path, ": short read (", file.gcount(), " of ", size, " bytes)");
  }
  return bytes;
}

void WriteFileAtomically(const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::string temp_path = path + ".tmp." + std::to_string(::getpid());
  FILE* file = std::fopen(temp_path.c_str(), "wb");
  SG_CHECK(file != nullptr, temp_path, ": cannot open for writing (", std::strerror(errno), ")");
  const size_t written = bytes.empty() ? 0 : std::fwrite(bytes.data(), 1, bytes.size(), file);
  const bool ok = written == bytes.size() && std::fflush(file) == 0 && ::fsync(fileno(file)) == 0;
  std::fclose(file);
  if (!ok) {
    std::remove(temp_path.c_str());
    SG_THROW(path, ": write failed after ", written, " of ", bytes.size(), " bytes");
  }
  if (std::rename(temp_path.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp_path.c_str());
    SG_THROW(path, ": cannot move the finished file into place (", reason, ")");
  }
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, std::vector<uint8_t>(text.begin(), text.end()));
}

void CheckOutputIsNotAnInput(const std::string& output_option, const std::string& output,
                             const std::vector<std::pair<std::string, std::string>>& inputs) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path out = fs::weakly_canonical(fs::absolute(output), error);
  for (const auto& [option, input] : inputs) {
    if (input.empty()) continue;
    const fs::path in = fs::weakly_canonical(fs::absolute(input), error);
    SG_CHECK(out != in, output_option, " ", output, " is also the input ", option, ": refusing to overwrite it");
  }
}

}  // namespace sceneglue
