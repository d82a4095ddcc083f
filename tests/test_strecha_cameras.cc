// Strecha .camera files: layout, pose direction, the pixel convention of K,
// and errors that name the file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <Eigen/Geometry>

#include "scene/camera_models.h"
#include "scene/strecha_cameras.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// K, distortion, R (camera-to-world), C, size, in the file's own layout.
void WriteCameraFile(const fs::path& path, const Eigen::Matrix3d& k, const Eigen::Matrix3d& world_from_cam,
                     const Eigen::Vector3d& center, const std::string& size = "640 480") {
  std::ofstream out(path);
  out.precision(17);
  for (int r = 0; r < 3; ++r) out << k(r, 0) << " " << k(r, 1) << " " << k(r, 2) << " \n";
  out << "0 0 0 \n";
  for (int r = 0; r < 3; ++r)
    out << world_from_cam(r, 0) << " " << world_from_cam(r, 1) << " " << world_from_cam(r, 2) << " \n";
  out << center.x() << " " << center.y() << " " << center.z() << " \n" << size << "\n";
}

struct Example {
  Eigen::Matrix3d k;
  Eigen::Matrix3d world_from_cam;
  Eigen::Vector3d center{0.3, -1.2, 4.0};
  Example() {
    k << 1000, 0, 320.25, 0, 1010, 240.75, 0, 0, 1;
    world_from_cam = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, -0.3).normalized()).toRotationMatrix();
  }
};

TEST(StrechaCameras, ProjectionMatchesTheFileAndKIsTakenAsWritten) {
  const auto dir = testing::ScratchDir("strecha_projection");
  const Example e;
  WriteCameraFile(dir / "0000.jpg.camera", e.k, e.world_from_cam, e.center);
  const StrechaCamera camera = ReadStrechaCamera((dir / "0000.jpg.camera").string());
  EXPECT_EQ(camera.camera.width, 640u);
  EXPECT_EQ(camera.camera.height, 480u);
  // The principal point is not shifted: Strecha's K is in COLMAP's pixels.
  ASSERT_EQ(camera.camera.params.size(), 4u);
  EXPECT_DOUBLE_EQ(camera.camera.params[0], 1000);
  EXPECT_DOUBLE_EQ(camera.camera.params[1], 1010);
  EXPECT_DOUBLE_EQ(camera.camera.params[2], 320.25);
  EXPECT_DOUBLE_EQ(camera.camera.params[3], 240.75);
  // x ~ K R^T (X - C), in COLMAP's pixels.
  for (const Eigen::Vector3d p_in_world :
       {Eigen::Vector3d(1, 0.5, 9), Eigen::Vector3d(-2, 1, 12), Eigen::Vector3d(0, -1, 7)}) {
    const Eigen::Vector3d h = e.k * e.world_from_cam.transpose() * (p_in_world - e.center);
    const Eigen::Vector2d expected = h.hnormalized();
    const Eigen::Vector2d got = ProjectToImage(camera.camera, camera.cam_from_world * p_in_world);
    EXPECT_NEAR((got - expected).norm(), 0.0, 1e-9) << p_in_world.transpose();
  }
}

TEST(StrechaCameras, ErrorsNameTheFileAndLine) {
  const auto dir = testing::ScratchDir("strecha_errors");
  const Example e;
  WriteCameraFile(dir / "short.camera", e.k, e.world_from_cam, e.center, "");
  try {
    ReadStrechaCamera((dir / "short.camera").string());
    FAIL() << "a file without its size line was accepted";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("short.camera: expected 9 lines"), std::string::npos) << error.what();
  }
  WriteCameraFile(dir / "text.camera", e.k, e.world_from_cam, e.center, "640 x480");
  try {
    ReadStrechaCamera((dir / "text.camera").string());
    FAIL() << "a non-number was accepted";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("text.camera:9: not a number"), std::string::npos) << error.what();
  }
  Eigen::Matrix3d not_rotation = e.world_from_cam;
  not_rotation(0, 0) += 0.1;
  WriteCameraFile(dir / "skew.camera", e.k, not_rotation, e.center);
  EXPECT_THROW(ReadStrechaCamera((dir / "skew.camera").string()), Error);
}

// The real files: 11 cameras sharing the K of images/K.txt, unshifted.
TEST(StrechaCameras, FountainP11CamerasShareTheKOfItsImages) {
  const fs::path scene = testing::SharedDir() / "data" / "posed" / "strecha_fountain-P11";
  if (!fs::exists(scene / "gt_dense_cameras")) GTEST_SKIP() << scene << " absent (../shared not beside the checkout)";
  std::ifstream k_file(scene / "images" / "K.txt");
  ASSERT_TRUE(k_file) << scene / "images" / "K.txt";
  double k[9];
  for (double& v : k) ASSERT_TRUE(k_file >> v);
  const auto cameras = ReadStrechaCameras((scene / "gt_dense_cameras").string());
  ASSERT_EQ(cameras.size(), 11u);
  for (const auto& [name, c] : cameras) {
    EXPECT_EQ(c.camera.width, 3072u) << name;
    EXPECT_NEAR(c.camera.params[0], k[0], 1e-6) << name;
    EXPECT_NEAR(c.camera.params[1], k[4], 1e-6) << name;
    EXPECT_NEAR(c.camera.params[2], k[2], 1e-6) << name;
    EXPECT_NEAR(c.camera.params[3], k[5], 1e-6) << name;
  }
}

}  // namespace
}  // namespace sceneglue
