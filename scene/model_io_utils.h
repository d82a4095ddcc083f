// Byte and line readers shared by the model-file readers (not a public
// interface): every read checks bounds and errors name the file (and line).
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/text_lines.h"

namespace sceneglue::internal {

// Little-endian reader over a whole file; every read checks the bounds.
class ByteReader {
 public:
  ByteReader(std::vector<uint8_t> bytes, std::string path) : bytes_(std::move(bytes)), path_(std::move(path)) {}
  template <typename T>
  T Read() {
    SG_CHECK(offset_ + sizeof(T) <= bytes_.size(), path_, ": truncated at byte ", offset_);
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  std::string ReadString() {
    const size_t end = offset_;
    size_t i = end;
    while (i < bytes_.size() && bytes_[i] != 0) ++i;
    SG_CHECK(i < bytes_.size(), path_, ": unterminated name at byte ", offset_);
    std::string text(reinterpret_cast<const char*>(bytes_.data() + offset_), i - offset_);
    offset_ = i + 1;
    return text;
  }
  // Guards counts read from the file against absurd allocations.
  uint64_t ReadCount(size_t min_bytes_per_item) {
    const uint64_t count = Read<uint64_t>();
    SG_CHECK(count <= (bytes_.size() - offset_) / std::max<size_t>(1, min_bytes_per_item), path_, ": count ", count,
             " at byte ", offset_ - 8, " exceeds the file size");
    return count;
  }
  bool AtEnd() const { return offset_ == bytes_.size(); }
  size_t Remaining() const { return bytes_.size() - offset_; }
  const std::string& Path() const { return path_; }

 private:
  std::vector<uint8_t> bytes_;
  std::string path_;
  size_t offset_ = 0;
};

class ByteWriter {
 public:
  template <typename T>
  void Write(T value) {
    const size_t offset = bytes_.size();
    bytes_.resize(offset + sizeof(T));
    std::memcpy(bytes_.data() + offset, &value, sizeof(T));
  }
  void WriteString(const std::string& text) {
    bytes_.insert(bytes_.end(), text.begin(), text.end());
    bytes_.push_back(0);
  }
  std::vector<uint8_t>& Bytes() { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// Text files: '#' comments and blank lines skipped; calls `parse` with each
// line's stream and number.
template <typename Parse>
void ForEachTextLine(const std::string& path, Parse parse) {
  std::ifstream file(path);
  SG_CHECK(file, path, ": cannot open");
  std::string line;
  size_t number = 0;
  while (std::getline(file, line)) {
    ++number;
    if (number == 1) StripByteOrderMark(line);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream stream(line);
    parse(stream, number, file);
  }
}

}  // namespace sceneglue::internal
