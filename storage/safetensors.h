// Reader and writer for the safetensors format (torch-free).
//
// Layout: u64 little-endian header length, a JSON header mapping tensor names
// to {dtype, shape, data_offsets} plus an optional "__metadata__" string map,
// then the raw little-endian C-contiguous data. Everything read is validated:
// header bounds, dtype names, shapes, byte counts and offsets against the size
// of the data section, and overlapping ranges.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sceneglue {

enum class DType { kF32, kF16, kBF16, kI64 };

// "F32", "F16", "BF16", "I64".
std::string DTypeName(DType dtype);
// Inverse of DTypeName; throws Error for any other name.
DType ParseDType(const std::string& name);
size_t DTypeSize(DType dtype);

struct SafeTensor {
  DType dtype = DType::kF32;
  std::vector<int64_t> shape;
  std::vector<uint8_t> data;  // numel * DTypeSize(dtype) bytes

  int64_t NumElements() const;
};

class SafetensorsFile {
 public:
  // Parses and validates a file; errors name the path and, where relevant, the key.
  static SafetensorsFile Read(const std::string& path);
  // Parses bytes already in memory; `source` names them in errors.
  static SafetensorsFile Parse(const std::vector<uint8_t>& bytes, const std::string& source);

  // Tensor names in file order (by data offset).
  const std::vector<std::string>& Names() const { return names_; }
  bool Has(const std::string& name) const { return tensors_.count(name) > 0; }
  // Throws Error naming the source and key when absent.
  const SafeTensor& Get(const std::string& name) const;
  const std::map<std::string, SafeTensor>& Tensors() const { return tensors_; }

  const std::map<std::string, std::string>& Metadata() const { return metadata_; }
  // Throws Error naming the source and key when absent.
  const std::string& MetadataValue(const std::string& key) const;
  const std::string& Source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> names_;
  std::map<std::string, SafeTensor> tensors_;
  std::map<std::string, std::string> metadata_;
};

// Serializes the tensors (in the given order) and metadata into safetensors bytes.
std::vector<uint8_t> SerializeSafetensors(const std::vector<std::pair<std::string, SafeTensor>>& tensors,
                                          const std::map<std::string, std::string>& metadata);

// Writes atomically (temporary file + rename): a failed write leaves no file.
void WriteSafetensors(const std::string& path, const std::vector<std::pair<std::string, SafeTensor>>& tensors,
                      const std::map<std::string, std::string>& metadata);

}  // namespace sceneglue
