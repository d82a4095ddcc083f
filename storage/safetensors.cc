#include "storage/safetensors.h"

#include <filesystem>

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

constexpr size_t kLengthFieldBytes = 8;
// A header beyond this is certainly corrupt; the reference implementation uses 100 MB.
constexpr uint64_t kMaxHeaderBytes = 100ull * 1024 * 1024;
constexpr size_t kHeaderAlignment = 8;

uint64_t ReadU64LittleEndian(const uint8_t* bytes) {
  uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}

void AppendU64LittleEndian(uint64_t value, std::vector<uint8_t>* out) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<uint8_t>(value >> (8 * i)));
}

}  // namespace

std::string DTypeName(DType dtype) {
  switch (dtype) {
    case DType::kF32:
      return "F32";
    case DType::kF16:
      return "F16";
    case DType::kBF16:
      return "BF16";
    case DType::kI64:
      return "I64";
  }
  SG_THROW("unknown DType value ", static_cast<int>(dtype));
}

DType ParseDType(const std::string& name) {
  if (name == "F32") return DType::kF32;
  if (name == "F16") return DType::kF16;
  if (name == "BF16") return DType::kBF16;
  if (name == "I64") return DType::kI64;
  SG_THROW("unsupported safetensors dtype '", name, "' (supported: F32, F16, BF16, I64)");
}

size_t DTypeSize(DType dtype) {
  switch (dtype) {
    case DType::kF32:
      return 4;
    case DType::kF16:
      return 2;
    case DType::kBF16:
      return 2;
    case DType::kI64:
      return 8;
  }
  SG_THROW("unknown DType value ", static_cast<int>(dtype));
}

int64_t SafeTensor::NumElements() const {
  int64_t count = 1;
  for (int64_t d : shape) count *= d;
  return count;
}

SafetensorsFile SafetensorsFile::Read(const std::string& path) {
  SG_CHECK(std::filesystem::is_regular_file(path), path, ": not a weights file (",
           std::filesystem::exists(path) ? "a folder or special file" : "no such file", ")");
  return Parse(ReadFileBytes(path), path);
}

SafetensorsFile SafetensorsFile::Parse(const std::vector<uint8_t>& bytes, const std::string& source) {
  SafetensorsFile file;
  file.source_ = source;
  SG_CHECK(bytes.size() >= kLengthFieldBytes, source, ": not a safetensors file (", bytes.size(),
           " bytes, shorter than the 8-byte header length)");
  const uint64_t header_length = ReadU64LittleEndian(bytes.data());
  SG_CHECK(header_length <= kMaxHeaderBytes, source, ": header length ", header_length, " exceeds the ",
           kMaxHeaderBytes, "-byte limit");
  SG_CHECK(header_length <= bytes.size() - kLengthFieldBytes, source, ": header length ", header_length,
           " runs past the end of the file (", bytes.size(), " bytes)");
  const char* header_begin = reinterpret_cast<const char*>(bytes.data() + kLengthFieldBytes);
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(header_begin, header_begin + header_length);
  } catch (const nlohmann::json::exception& e) {
    SG_THROW(source, ": the JSON header does not parse: ", e.what());
  }
  SG_CHECK(header.is_object(), source, ": the JSON header is not an object");

  const size_t data_begin = kLengthFieldBytes + header_length;
  const uint64_t data_size = bytes.size() - data_begin;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  std::vector<std::pair<uint64_t, std::string>> order;

  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& key = it.key();
    if (key == "__metadata__") {
      SG_CHECK(it->is_object(), source, ": __metadata__ is not an object");
      for (auto m = it->begin(); m != it->end(); ++m) {
        SG_CHECK(m->is_string(), source, ": __metadata__[\"", m.key(), "\"] is not a string");
        file.metadata_[m.key()] = m->get<std::string>();
      }
      continue;
    }
    const nlohmann::json& entry = *it;
    SG_CHECK(entry.is_object() && entry.contains("dtype") && entry.contains("shape") && entry.contains("data_offsets"),
             source, ": tensor '", key, "' needs dtype, shape and data_offsets");
    SafeTensor tensor;
    SG_CHECK(entry["dtype"].is_string(), source, ": tensor '", key, "': dtype is not a string");
    try {
      tensor.dtype = ParseDType(entry["dtype"].get<std::string>());
    } catch (const Error& e) {
      SG_THROW(source, ": tensor '", key, "': ", e.what());
    }
    SG_CHECK(entry["shape"].is_array(), source, ": tensor '", key, "': shape is not an array");
    uint64_t numel = 1;
    for (const auto& d : entry["shape"]) {
      SG_CHECK(d.is_number_integer() && d.get<int64_t>() >= 0, source, ": tensor '", key,
               "': shape entries must be non-negative integers");
      const uint64_t dim = d.get<uint64_t>();
      SG_CHECK(dim == 0 || numel <= std::numeric_limits<uint64_t>::max() / dim, source, ": tensor '", key,
               "': shape overflows");
      numel *= dim;
      tensor.shape.push_back(static_cast<int64_t>(dim));
    }
    const auto& offsets = entry["data_offsets"];
    SG_CHECK(
        offsets.is_array() && offsets.size() == 2 && offsets[0].is_number_unsigned() && offsets[1].is_number_unsigned(),
        source, ": tensor '", key, "': data_offsets must be two non-negative integers");
    const uint64_t begin = offsets[0].get<uint64_t>();
    const uint64_t end = offsets[1].get<uint64_t>();
    SG_CHECK(begin <= end, source, ": tensor '", key, "': data_offsets [", begin, ", ", end, "] are reversed");
    SG_CHECK(end <= data_size, source, ": tensor '", key, "': data_offsets end ", end, " is past the data section (",
             data_size, " bytes)");
    const uint64_t expected = numel * DTypeSize(tensor.dtype);
    SG_CHECK(end - begin == expected, source, ": tensor '", key, "': holds ", end - begin, " bytes but dtype ",
             DTypeName(tensor.dtype), " and its shape need ", expected);
    tensor.data.assign(bytes.begin() + data_begin + begin, bytes.begin() + data_begin + end);
    ranges.emplace_back(begin, end);
    order.emplace_back(begin, key);
    file.tensors_.emplace(key, std::move(tensor));
  }

  std::sort(ranges.begin(), ranges.end());
  for (size_t i = 1; i < ranges.size(); ++i) {
    SG_CHECK(ranges[i].first >= ranges[i - 1].second, source, ": tensor data ranges overlap at byte ", ranges[i].first);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [offset, name] : order) file.names_.push_back(name);
  return file;
}

const SafeTensor& SafetensorsFile::Get(const std::string& name) const {
  auto it = tensors_.find(name);
  SG_CHECK(it != tensors_.end(), source_, ": no tensor named '", name, "'");
  return it->second;
}

const std::string& SafetensorsFile::MetadataValue(const std::string& key) const {
  auto it = metadata_.find(key);
  SG_CHECK(it != metadata_.end(), source_, ": __metadata__ has no key '", key, "'");
  return it->second;
}

std::vector<uint8_t> SerializeSafetensors(const std::vector<std::pair<std::string, SafeTensor>>& tensors,
                                          const std::map<std::string, std::string>& metadata) {
  // nlohmann::ordered_json keeps the header in insertion order, like the reference writer.
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  uint64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    SG_CHECK(name != "__metadata__" && !name.empty(), "invalid tensor name '", name, "'");
    SG_CHECK(!header.contains(name), "duplicate tensor name '", name, "'");
    const uint64_t bytes = static_cast<uint64_t>(tensor.NumElements()) * DTypeSize(tensor.dtype);
    SG_CHECK(tensor.data.size() == bytes, "tensor '", name, "' has ", tensor.data.size(),
             " bytes of data but its dtype and shape need ", bytes);
    header[name] = {
        {"dtype", DTypeName(tensor.dtype)}, {"shape", tensor.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string header_text = header.dump();
  // Pad with spaces so the data section starts 8-byte aligned.
  while ((header_text.size() % kHeaderAlignment) != 0) header_text.push_back(' ');

  std::vector<uint8_t> out;
  out.reserve(kLengthFieldBytes + header_text.size() + offset);
  AppendU64LittleEndian(header_text.size(), &out);
  out.insert(out.end(), header_text.begin(), header_text.end());
  for (const auto& [name, tensor] : tensors) {
    out.insert(out.end(), tensor.data.begin(), tensor.data.end());
  }
  return out;
}

void WriteSafetensors(const std::string& path, const std::vector<std::pair<std::string, SafeTensor>>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  WriteFileAtomically(path, SerializeSafetensors(tensors, metadata));
}

}  // namespace sceneglue
