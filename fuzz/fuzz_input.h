// Shared by the fuzz targets: the input as a file (most readers take paths),
// a byte reader for structure-aware targets, and the rule that only
// sceneglue::Error may leave a reader. Any other exception, a crash or a
// sanitizer report is a finding.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "util/error.h"

namespace sceneglue::fuzz {

// A per-process folder in memory (/dev/shm when present) for input files.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
    std::filesystem::path d = base / ("sceneglue-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = ScratchDir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return path.string();
}

// Consumes the input front to back; past the end it yields zeros.
class ByteStream {
 public:
  ByteStream(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint32_t U32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = v << 8 | Byte();
    return v;
  }
  float Float() {
    const uint32_t bits = U32();
    float f;
    static_assert(sizeof(f) == sizeof(bits));
    std::memcpy(&f, &bits, sizeof(f));
    return f;
  }
  size_t Remaining() const { return size_ - std::min(pos_, size_); }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0;
};

// Runs a reader: its Errors are the expected outcome of bad input.
template <typename Call>
void ExpectOnlyErrors(Call&& call) {
  try {
    call();
  } catch (const Error&) {
  }
}

}  // namespace sceneglue::fuzz
