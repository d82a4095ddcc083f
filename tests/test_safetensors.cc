// Safetensors reader/writer: round trips of every dtype and the validation of
// corrupt headers, offsets and sizes.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "storage/safetensors.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

SafeTensor MakeTensor(DType dtype, std::vector<int64_t> shape, uint8_t seed) {
  SafeTensor t;
  t.dtype = dtype;
  t.shape = std::move(shape);
  t.data.resize(t.NumElements() * DTypeSize(dtype));
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = static_cast<uint8_t>(seed + 7 * i);
  return t;
}

std::vector<uint8_t> ValidFile() {
  return SerializeSafetensors({{"a", MakeTensor(DType::kF32, {2, 3}, 1)}, {"b", MakeTensor(DType::kI64, {}, 2)}},
                              {{"config", "{}"}});
}

// Rewrites the JSON header of a serialized file (keeping the length field right).
std::vector<uint8_t> WithHeader(const std::vector<uint8_t>& file, const std::string& header) {
  uint64_t old_length = 0;
  std::memcpy(&old_length, file.data(), 8);
  std::vector<uint8_t> out(8);
  const uint64_t length = header.size();
  std::memcpy(out.data(), &length, 8);
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), file.begin() + 8 + old_length, file.end());
  return out;
}

TEST(Safetensors, RoundTripsEveryDtypeAndMetadata) {
  const std::vector<std::pair<std::string, SafeTensor>> tensors = {{"f32", MakeTensor(DType::kF32, {3, 4, 1}, 3)},
                                                                   {"f16", MakeTensor(DType::kF16, {5}, 4)},
                                                                   {"bf16", MakeTensor(DType::kBF16, {2, 2}, 5)},
                                                                   {"i64", MakeTensor(DType::kI64, {}, 6)},
                                                                   {"empty", MakeTensor(DType::kF32, {0, 7}, 7)}};
  const auto path = testing::ScratchDir("safetensors_roundtrip") / "t.safetensors";
  WriteSafetensors(path.string(), tensors, {{"config", "{\"x\": 1}"}, {"seed", "9"}});
  const SafetensorsFile file = SafetensorsFile::Read(path.string());
  EXPECT_EQ(file.Names(), (std::vector<std::string>{"f32", "f16", "bf16", "i64", "empty"}));
  for (const auto& [name, expected] : tensors) {
    const SafeTensor& got = file.Get(name);
    EXPECT_EQ(got.dtype, expected.dtype) << name;
    EXPECT_EQ(got.shape, expected.shape) << name;
    EXPECT_EQ(got.data, expected.data) << name;
  }
  EXPECT_EQ(file.MetadataValue("config"), "{\"x\": 1}");
  EXPECT_EQ(file.MetadataValue("seed"), "9");
  // Data is 8-byte aligned: the header length is a multiple of 8.
  const auto bytes = SerializeSafetensors(tensors, {});
  uint64_t header_length = 0;
  std::memcpy(&header_length, bytes.data(), 8);
  EXPECT_EQ(header_length % 8, 0u);
}

TEST(Safetensors, ReadsTheReferenceFixturesLayout) {
  const auto path = testing::FixturesDir() / "small_weights.safetensors";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "fixtures not found at " << path;
  const SafetensorsFile file = SafetensorsFile::Read(path.string());
  EXPECT_EQ(file.Names().size(), 102u);
  EXPECT_EQ(file.Names().front(), "bin_score");
  EXPECT_EQ(file.Get("wave_kenc.x_proj.0.weight").shape, (std::vector<int64_t>{256, 64, 1}));
  EXPECT_EQ(file.Get("wave_kenc.x_proj.1.num_batches_tracked").dtype, DType::kI64);
  EXPECT_NE(file.MetadataValue("config").find("descriptor_dim"), std::string::npos);
}

TEST(Safetensors, RejectsTruncatedAndOversizedHeaders) {
  const auto file = ValidFile();
  EXPECT_THROW(SafetensorsFile::Parse({1, 2, 3}, "short"), Error);
  std::vector<uint8_t> huge = file;
  const uint64_t length = file.size();  // longer than what follows the length field
  std::memcpy(huge.data(), &length, 8);
  try {
    SafetensorsFile::Parse(huge, "huge.safetensors");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("huge.safetensors"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("past the end"), std::string::npos);
  }
  EXPECT_THROW(SafetensorsFile::Parse(WithHeader(file, "{not json"), "bad"), Error);
}

TEST(Safetensors, RejectsBadOffsetsDtypesAndSizes) {
  const auto file = ValidFile();  // data section: 24 + 8 bytes
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,40]}})", "past the data section"},
      {R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,20]}})", "need 24"},
      {R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[24,0]}})", "reversed"},
      {R"({"a":{"dtype":"U7","shape":[2,3],"data_offsets":[0,24]}})", "unsupported safetensors dtype"},
      {R"({"a":{"dtype":"F32","shape":[-2,3],"data_offsets":[0,24]}})", "non-negative"},
      {R"({"a":{"dtype":"F32","shape":[2,3]}})", "data_offsets"},
      {R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,24]},"b":{"dtype":"F32","shape":[2],"data_offsets":[16,24]}})",
       "overlap"},
  };
  for (const auto& [header, expected] : cases) {
    try {
      SafetensorsFile::Parse(WithHeader(file, header), "case.safetensors");
      ADD_FAILURE() << "accepted: " << header;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << "header " << header << " gave: " << e.what();
    }
  }
}

TEST(Safetensors, FailedWriteLeavesNoFile) {
  const auto dir = testing::ScratchDir("safetensors_failed_write");
  const auto path = dir / "missing_folder" / "w.safetensors";
  EXPECT_THROW(WriteSafetensors(path.string(), {{"a", MakeTensor(DType::kF32, {1}, 0)}}, {}), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
  // A tensor whose bytes do not fit its shape is refused before anything is written.
  SafeTensor bad = MakeTensor(DType::kF32, {2}, 0);
  bad.data.pop_back();
  EXPECT_THROW(WriteSafetensors((dir / "bad.safetensors").string(), {{"bad", bad}}, {}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.safetensors"));
}

}  // namespace
}  // namespace sceneglue
