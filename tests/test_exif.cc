// EXIF focal-length priors from hand-built APP1 segments in real JPEG files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "features/exif.h"
#include "tests/test_paths.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// A TIFF block: IFD0 with the Exif pointer, an Exif IFD with `entries`
// (tag, type, value) where RATIONAL values are written after the IFD.
std::vector<uint8_t> Tiff(bool little, const std::vector<std::tuple<uint16_t, uint16_t, double>>& entries) {
  std::vector<uint8_t> t;
  auto u16 = [&](uint16_t v) {
    if (little) {
      t.push_back(v & 0xFF);
      t.push_back(v >> 8);
    } else {
      t.push_back(v >> 8);
      t.push_back(v & 0xFF);
    }
  };
  auto u32 = [&](uint32_t v) {
    if (little) {
      for (int i = 0; i < 4; ++i) t.push_back((v >> (8 * i)) & 0xFF);
    } else {
      for (int i = 3; i >= 0; --i) t.push_back((v >> (8 * i)) & 0xFF);
    }
  };
  t.push_back(little ? 'I' : 'M');
  t.push_back(little ? 'I' : 'M');
  u16(42);
  u32(8);  // IFD0 at 8: one entry
  u16(1);
  u16(0x8769);
  u16(4);
  u32(1);
  u32(26);  // Exif IFD at 8 + 2 + 12 + 4 = 26
  u32(0);
  const uint32_t exif_size = 2 + 12 * static_cast<uint32_t>(entries.size()) + 4;
  uint32_t rational_at = 26 + exif_size;
  u16(static_cast<uint16_t>(entries.size()));
  std::vector<std::pair<uint32_t, uint32_t>> rationals;
  for (const auto& [tag, type, value] : entries) {
    u16(tag);
    u16(type);
    u32(1);
    if (type == 5) {
      u32(rational_at);
      rational_at += 8;
      rationals.emplace_back(static_cast<uint32_t>(value * 1000), 1000);
    } else if (type == 3) {
      u16(static_cast<uint16_t>(value));
      u16(0);
    } else {
      u32(static_cast<uint32_t>(value));
    }
  }
  u32(0);
  for (const auto& [num, den] : rationals) {
    u32(num);
    u32(den);
  }
  return t;
}

std::string JpegWithExif(const fs::path& path, const std::vector<uint8_t>& tiff) {
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(60, 80, CV_8U, cv::Scalar(100)), jpeg);
  std::vector<uint8_t> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), tiff.begin(), tiff.end());
  const size_t length = app1.size() - 2;
  app1[2] = static_cast<uint8_t>(length >> 8);
  app1[3] = static_cast<uint8_t>(length & 0xFF);
  jpeg.insert(jpeg.begin() + 2, app1.begin(), app1.end());
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  // The image must still decode.
  EXPECT_FALSE(cv::imread(path.string()).empty());
  return path.string();
}

TEST(Exif, FocalLengthIn35mmFilmInBothByteOrders) {
  const fs::path dir = testing::ScratchDir("exif");
  for (bool little : {true, false}) {
    const std::string path = JpegWithExif(dir / (little ? "ii.jpg" : "mm.jpg"), Tiff(little, {{0xA405, 3, 28}}));
    const auto focal = ReadExifFocalLength(path, 4000, 3000);
    ASSERT_TRUE(focal.has_value());
    EXPECT_NEAR(focal->focal_length_px, 28.0 / 36.0 * 4000, 1e-9);
    EXPECT_EQ(focal->source, "FocalLengthIn35mmFilm");
  }
}

TEST(Exif, FocalLengthWithFocalPlaneResolution) {
  const fs::path dir = testing::ScratchDir("exif_plane");
  // 5.2 mm lens, 1000 px per cm on the sensor, image stored at half the sensor width.
  const std::string path =
      JpegWithExif(dir / "a.jpg", Tiff(true, {{0x920A, 5, 5.2}, {0xA002, 4, 4000}, {0xA20E, 5, 1000}, {0xA210, 3, 3}}));
  const auto focal = ReadExifFocalLength(path, 2000, 1500);
  ASSERT_TRUE(focal.has_value());
  EXPECT_NEAR(focal->focal_length_px, 5.2 * 100 * 0.5, 1e-6);
}

TEST(Exif, AbsentOrBrokenExifGivesNothing) {
  const fs::path dir = testing::ScratchDir("exif_none");
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(20, 20, CV_8U, cv::Scalar(0)), jpeg);
  std::ofstream(dir / "plain.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  EXPECT_FALSE(ReadExifFocalLength((dir / "plain.jpg").string(), 20, 20).has_value());
  std::vector<uint8_t> truncated = Tiff(true, {{0xA405, 3, 28}});
  truncated.resize(20);  // the Exif IFD pointer leads outside the block
  EXPECT_FALSE(ReadExifFocalLength(JpegWithExif(dir / "cut.jpg", truncated), 20, 20).has_value());
  EXPECT_FALSE(ReadExifFocalLength((dir / "missing.jpg").string(), 20, 20).has_value());
  const fs::path sacre = testing::SharedDir() / "data" / "sacre_coeur" / "mapping" / "02928139_3448003521.jpg";
  if (fs::exists(sacre)) {
    EXPECT_FALSE(ReadExifFocalLength(sacre.string(), 100, 100).has_value());  // these photos carry no EXIF
  }
}

}  // namespace
}  // namespace sceneglue
