// Sizes taken from files are bounded before anything is allocated, with the
// file named and the override option said; truncated files are errors, not
// zero-filled data; Windows line endings and byte-order marks read normally.
#include <gtest/gtest.h>

#include <hdf5.h>
#include <matio.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "features/image_header.h"
#include "features/sift_extractor.h"
#include "localization/inloc_dataset.h"
#include "scene/camera_models.h"
#include "scene/model_io.h"
#include "storage/h5_file.h"
#include "tests/test_cameras.h"
#include "tests/test_paths.h"
#include "util/error.h"
#include "util/input_limits.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// Restores the process-wide limits when a test ends.
struct ScopedLimits {
  InputLimits saved = GetInputLimits();
  explicit ScopedLimits(const InputLimits& limits) { SetInputLimits(limits); }
  ~ScopedLimits() { SetInputLimits(saved); }
};

void ExpectErrorContaining(const std::function<void()>& call, const std::vector<std::string>& needles) {
  try {
    call();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    for (const std::string& needle : needles)
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void WriteBytes(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

void PutBigEndian32(std::string* bytes, size_t at, uint32_t value) {
  for (int k = 0; k < 4; ++k) (*bytes)[at + k] = static_cast<char>(value >> (24 - 8 * k));
}

TEST(InputLimits, ImageHeadersAreReadBeforeDecoding) {
  const fs::path dir = testing::ScratchDir("limits_headers");
  const cv::Mat image(48, 64, CV_8UC1, cv::Scalar(120));
  cv::imwrite((dir / "a.png").string(), image);
  cv::imwrite((dir / "a.jpg").string(), image);
  for (const char* name : {"a.png", "a.jpg"}) {
    const auto size = ReadImageHeaderSize((dir / name).string());
    ASSERT_TRUE(size.has_value()) << name;
    EXPECT_EQ(size->width, 64);
    EXPECT_EQ(size->height, 48);
  }
  EXPECT_FALSE(ReadImageHeaderSize((dir / "missing.png").string()).has_value());
}

TEST(InputLimits, AHugePngHeaderIsRefusedNamingTheFileAndTheOption) {
  const fs::path dir = testing::ScratchDir("limits_png");
  cv::imwrite((dir / "small.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(120)));
  // The IHDR of a 60000 x 60000 image in front of a tiny one's data: OpenCV
  // would assert (or allocate 3.6 GB); the header check refuses it first.
  std::string bytes = Bytes(dir / "small.png");
  PutBigEndian32(&bytes, 16, 60000);
  PutBigEndian32(&bytes, 20, 60000);
  WriteBytes(dir / "huge.png", bytes);
  ExpectErrorContaining([&] { ReadGrayImage((dir / "huge.png").string()); },
                        {"huge.png", "60000x60000", "--max-image-pixels"});
}

TEST(InputLimits, TheImageLimitCanBeRaisedForLargeImages) {
  const fs::path dir = testing::ScratchDir("limits_override");
  const fs::path path = dir / "panorama.jpg";
  cv::imwrite(path.string(), cv::Mat(600, 2000, CV_8UC1, cv::Scalar(90)));
  InputLimits small;
  small.max_image_pixels = 1000000;  // below the image's 1.2 MP
  {
    const ScopedLimits limits(small);
    ExpectErrorContaining([&] { ReadGrayImage(path.string()); }, {"panorama.jpg", "1200000", "1000000"});
  }
  InputLimits large;
  large.max_image_pixels = 2000000;
  const ScopedLimits limits(large);
  EXPECT_EQ(ReadGrayImage(path.string()).cols, 2000);
  EXPECT_THROW(SetInputLimits(InputLimits{0, 1}), Error);
}

TEST(InputLimits, AnHdf5DatasetDeclaringTerabytesIsRefusedBeforeAllocating) {
  const fs::path path = testing::ScratchDir("limits_h5") / "bomb.h5";
  {
    // A chunked dataset of 10^6 x 10^6 floats with nothing written: a file of a few KB.
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[2] = {1000000, 1000000}, chunk[2] = {64, 64};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t properties = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(properties, 2, chunk);
    const hid_t group = H5Gcreate2(file, "img.png", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t dataset = H5Dcreate2(group, "keypoints", H5T_IEEE_F32LE, space, H5P_DEFAULT, properties, H5P_DEFAULT);
    // A root attribute that is an array of two strings (H5Aread would write both into one buffer).
    const hid_t string_type = H5Tcopy(H5T_C_S1);
    H5Tset_size(string_type, 4);
    const hsize_t two = 2;
    const hid_t attribute_space = H5Screate_simple(1, &two, nullptr);
    const hid_t attribute =
        H5Acreate2(file, "sceneglue_options", string_type, attribute_space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attribute, string_type, "abcdefgh");
    for (hid_t id : {attribute}) H5Aclose(id);
    H5Sclose(attribute_space);
    H5Tclose(string_type);
    H5Dclose(dataset);
    H5Gclose(group);
    H5Pclose(properties);
    H5Sclose(space);
    H5Fclose(file);
  }
  ASSERT_LT(fs::file_size(path), 100000u);
  const H5File file(path.string(), H5Mode::kReadOnly);
  std::vector<hsize_t> shape;
  ExpectErrorContaining([&] { file.ReadFloat("img.png/keypoints", &shape); },
                        {"bomb.h5", "img.png/keypoints", "1000000 x 1000000", "--max-dataset-bytes"});
  ExpectErrorContaining([&] { file.ReadStringAttribute("", "sceneglue_options"); }, {"bomb.h5", "not a single string"});
}

TEST(InputLimits, TruncatedMatFilesAreErrorsNotZeroFilledPoints) {
  const fs::path dir = testing::ScratchDir("limits_mat");
  CutoutXYZ cutout;
  cutout.height = 30;
  cutout.width = 40;
  for (int i = 0; i < 30 * 40 * 3; ++i) cutout.xyz.push_back(1.0f + i % 7);
  const fs::path whole = dir / "whole.jpg.mat";
  WriteCutoutXYZ(whole.string(), cutout);
  EXPECT_EQ(ReadCutoutXYZ(whole.string()).xyz, cutout.xyz);
  const std::string bytes = Bytes(whole);
  for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t{200}, size_t{100}}) {
    const fs::path cut = dir / ("cut_" + std::to_string(keep) + ".mat");
    WriteBytes(cut, bytes.substr(0, keep));
    ExpectErrorContaining([&] { ReadCutoutXYZ(cut.string()); }, {cut.filename().string()});
  }
  // A compressed variable cut short: matio inflates what there is and only logs.
  const fs::path compressed = dir / "compressed.mat";
  {
    size_t dims[3] = {30, 40, 3};
    std::vector<double> values(30 * 40 * 3);
    for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>((i * 7919) % 1000) / 7.0;
    mat_t* mat = Mat_CreateVer(compressed.c_str(), nullptr, MAT_FT_MAT5);
    matvar_t* var = Mat_VarCreate("XYZcut", MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, values.data(), 0);
    Mat_VarWrite(mat, var, MAT_COMPRESSION_ZLIB);
    Mat_VarFree(var);
    Mat_Close(mat);
  }
  ASSERT_EQ(ReadCutoutXYZ(compressed.string()).height, 30);
  const std::string compressed_bytes = Bytes(compressed);
  const fs::path cut = dir / "compressed_cut.mat";
  WriteBytes(cut, compressed_bytes.substr(0, compressed_bytes.size() * 2 / 3));
  ExpectErrorContaining([&] { ReadCutoutXYZ(cut.string()); }, {"compressed_cut.mat", "truncated"});
}

TEST(InputLimits, TextModelsWithCrlfAndAByteOrderMarkReadNormally) {
  Reconstruction model;
  model.cameras[1] = testing::PinholeCamera(1, 640, 480, 500, 510);
  for (uint32_t id : {1u, 2u}) {
    ModelImage image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = "img" + std::to_string(id) + ".png";
    image.cam_from_world = Rigid3d(Eigen::Quaterniond(1, 0.1 * id, 0, 0), Eigen::Vector3d(id, 2, 3));
    image.points2D = {Eigen::Vector2d(10.5, 20.25), Eigen::Vector2d(30, 40)};
    image.point3D_ids = {7, kInvalidPoint3DId};
    model.images[id] = image;
  }
  ModelPoint3D point;
  point.xyz = Eigen::Vector3d(1, 2, 3);
  point.error = 0.5;
  point.track = {{1, 0}, {2, 0}};
  model.points3D[7] = point;
  const fs::path dir = testing::ScratchDir("limits_crlf");
  const fs::path unix_dir = dir / "unix", windows_dir = dir / "windows";
  fs::create_directories(unix_dir);
  fs::create_directories(windows_dir);
  WriteModel(model, unix_dir.string(), ModelFormat::kText);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    std::string text = Bytes(unix_dir / name), crlf = "\xEF\xBB\xBF";
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    WriteBytes(windows_dir / name, crlf);
  }
  const Reconstruction read = ReadModel(windows_dir.string());
  const fs::path again = dir / "again";
  fs::create_directories(again);
  WriteModel(read, again.string(), ModelFormat::kText);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    EXPECT_EQ(Bytes(again / name), Bytes(unix_dir / name)) << name;
  }
}

}  // namespace
}  // namespace sceneglue
