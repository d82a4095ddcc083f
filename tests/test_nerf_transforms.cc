// NeRF transforms.json cameras: OpenGL camera axes to COLMAP's, the round
// trip through the writer, errors that name the file, the frame and the key,
// and multiview/fox's file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <Eigen/Geometry>

#include "scene/camera_models.h"
#include "scene/nerf_transforms.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// The camera sits at C = (1, 2, 3) with the identity transform: in OpenGL axes
// it looks down world -z with world +y up. A point 5 m in front of it and 1 m
// up projects above the principal point (COLMAP's y points down), in front.
TEST(NerfTransforms, OpenGlCameraAxesBecomeColmapCamFromWorld) {
  const fs::path dir = testing::ScratchDir("nerf_axes");
  fs::create_directories(dir / "images");
  WriteText(dir / "transforms.json", R"({"w": 640, "h": 480, "fl_x": 500, "fl_y": 510, "cx": 320.5, "cy": 240.25,
    "frames": [{"file_path": "images/a.jpg",
                "transform_matrix": [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]]}]})");
  const Reconstruction model = ReadNerfTransforms((dir / "transforms.json").string(), (dir / "images").string());
  ASSERT_EQ(model.images.size(), 1u);
  const ModelImage& image = model.images.begin()->second;
  EXPECT_EQ(image.name, "a.jpg");
  const Camera& camera = model.cameras.at(image.camera_id);
  EXPECT_EQ(camera.Model().name, "PINHOLE");
  EXPECT_EQ(camera.params, (std::vector<double>{500, 510, 320.5, 240.25}));
  const Eigen::Vector3d center = image.cam_from_world.Inverse().translation;
  EXPECT_LT((center - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  const Eigen::Vector3d p_in_cam = image.cam_from_world * Eigen::Vector3d(1, 3, -2);
  EXPECT_NEAR(p_in_cam.z(), 5.0, 1e-12) << "in front of the camera";
  EXPECT_NEAR(p_in_cam.y(), -1.0, 1e-12) << "world up is image up: COLMAP's y is negative";
  EXPECT_NEAR(p_in_cam.x(), 0.0, 1e-12);
}

TEST(NerfTransforms, WriteThenReadKeepsPosesAndIntrinsics) {
  const fs::path dir = testing::ScratchDir("nerf_round_trip");
  Reconstruction model;
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelByName("OPENCV").id;
  camera.width = 1080;
  camera.height = 1920;
  camera.params = {1375.5, 1374.5, 554.6, 965.3, 0.058, -0.08, -0.001, 0.0002};
  model.cameras[1] = camera;
  for (uint32_t id = 1; id <= 5; ++id) {
    ModelImage image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = "sub/" + std::to_string(id) + ".jpg";
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3 * id, Eigen::Vector3d(0.1 * id, 1.0, -0.4).normalized()));
    image.cam_from_world = Rigid3d(q, Eigen::Vector3d(0.5 * id, -1.0, 2.0 + id));
    model.images[id] = image;
  }
  const std::string path = (dir / "transforms.json").string();
  WriteNerfTransforms(model, path, "images/");
  const Reconstruction back = ReadNerfTransforms(path, (dir / "images").string());
  ASSERT_EQ(back.images.size(), model.images.size());
  ASSERT_EQ(back.cameras.size(), 1u);
  EXPECT_EQ(back.cameras.begin()->second.Model().name, "OPENCV");
  for (size_t k = 0; k < camera.params.size(); ++k)
    EXPECT_DOUBLE_EQ(back.cameras.begin()->second.params[k], camera.params[k]);
  for (const auto& [id, image] : model.images) {
    const ModelImage* read = back.FindImageByName(image.name);
    ASSERT_TRUE(read) << image.name;
    EXPECT_LT(read->cam_from_world.rotation.angularDistance(image.cam_from_world.rotation), 1e-12) << image.name;
    EXPECT_LT((read->cam_from_world.translation - image.cam_from_world.translation).norm(), 1e-12) << image.name;
  }
}

TEST(NerfTransforms, ErrorsNameTheFileTheFrameAndTheKey) {
  const fs::path dir = testing::ScratchDir("nerf_errors");
  auto message = [&](const std::string& text) {
    WriteText(dir / "t.json", text);
    try {
      ReadNerfTransforms((dir / "t.json").string());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string path = (dir / "t.json").string();
  EXPECT_NE(message("{not json").find(path + ": not JSON"), std::string::npos);
  EXPECT_NE(message(R"({"frames": []})").find("no 'frames'"), std::string::npos);
  const std::string camera = R"("w": 64, "h": 48, "fl_x": 50, )";
  EXPECT_NE(message("{" + camera + R"("frames": [{"file_path": "a.jpg"}]})").find(path + ": frame 0: needs a 4x4"),
            std::string::npos);
  EXPECT_NE(message("{" + camera + R"("frames": [{"file_path": "a.jpg", "transform_matrix":
              [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}]})")
                .find("frame 0: transform_matrix's 3x3 part is not a rotation"),
            std::string::npos);
  EXPECT_NE(message(R"({"frames": [{"file_path": "a.jpg", "transform_matrix":
              [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}]})")
                .find("frame 0: needs the image size"),
            std::string::npos);
  EXPECT_NE(message("{" + camera + R"("frames": [{"transform_matrix": []}]})").find("frame 0: needs a 'file_path'"),
            std::string::npos);
}

TEST(NerfTransforms, ReadsTheFoxScene) {
  const fs::path scene = testing::SharedDir() / "data" / "multiview" / "fox";
  if (!fs::exists(scene / "transforms.json")) GTEST_SKIP() << scene << " absent (../shared not beside the checkout)";
  const Reconstruction model = ReadNerfTransforms((scene / "transforms.json").string(), (scene / "images").string());
  ASSERT_EQ(model.cameras.size(), 1u);
  const Camera& camera = model.cameras.begin()->second;
  EXPECT_EQ(camera.Model().name, "OPENCV");
  EXPECT_EQ(camera.width, 1080u);
  EXPECT_EQ(camera.height, 1920u);
  size_t present = 0;  // the snapshot holds 50 of the file's frames (docs: data/PROVENANCE.md)
  for (const auto& [id, image] : model.images) present += fs::exists(scene / "images" / image.name);
  EXPECT_GE(present, 40u) << "the frames name the images of fox/images";
  // The photos circle the figurine: the point nearest to all optical axes (least squares) is in front of every
  // camera (it would be behind them all with OpenGL's z taken for COLMAP's).
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& [id, image] : model.images) {
    const Rigid3d world_from_cam = image.cam_from_world.Inverse();
    const Eigen::Vector3d axis = world_from_cam.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d off_axis = Eigen::Matrix3d::Identity() - axis * axis.transpose();
    a += off_axis;
    b += off_axis * world_from_cam.translation;
  }
  const Eigen::Vector3d convergence = a.ldlt().solve(b);
  for (const auto& [id, image] : model.images) {
    EXPECT_GT((image.cam_from_world * convergence).z(), 0.0) << image.name << " faces away from the figurine";
  }
}

}  // namespace
}  // namespace sceneglue
