#include "scene/strecha_cameras.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "util/error.h"

namespace sceneglue {

namespace fs = std::filesystem;

StrechaCamera ReadStrechaCamera(const std::string& path) {
  std::ifstream file(path);
  SG_CHECK(file, path, ": cannot open");
  std::vector<std::vector<double>> rows;
  std::string line;
  size_t number = 0;
  while (std::getline(file, line)) {
    ++number;
    std::istringstream in(line);
    std::vector<double> values;
    double v;
    while (in >> v) values.push_back(v);
    if (!in.eof()) SG_THROW(path, ":", number, ": not a number in '", line, "'");
    if (!values.empty()) rows.push_back(values);
  }
  SG_CHECK(rows.size() == 9, path, ": expected 9 lines (K, distortion, R, C, size), got ", rows.size());
  for (size_t r : {0, 1, 2, 4, 5, 6, 7}) SG_CHECK(rows[r].size() == 3, path, ": line ", r + 1, " needs 3 numbers");
  SG_CHECK(rows[8].size() == 2, path, ": line 9 needs 'width height'");
  Eigen::Matrix3d world_from_cam;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) world_from_cam(r, c) = rows[4 + r][c];
  SG_CHECK((world_from_cam * world_from_cam.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-4, path,
           ": R is not a rotation");
  const Eigen::Vector3d center(rows[7][0], rows[7][1], rows[7][2]);
  StrechaCamera result;
  const Eigen::Quaterniond rotation(world_from_cam.transpose());
  result.cam_from_world = Rigid3d(rotation, -(rotation.normalized() * center));
  result.camera.model_id = CameraModelByName("PINHOLE").id;
  result.camera.width = static_cast<uint64_t>(rows[8][0]);
  result.camera.height = static_cast<uint64_t>(rows[8][1]);
  // K as written: it is already in COLMAP's convention (see the header).
  result.camera.params = {rows[0][0], rows[1][1], rows[0][2], rows[1][2]};
  result.camera.prior_focal_length = true;
  result.camera.Check(path);
  return result;
}

std::map<std::string, StrechaCamera> ReadStrechaCameras(const std::string& dir) {
  std::map<std::string, StrechaCamera> cameras;
  SG_CHECK(fs::is_directory(dir), dir, ": not a folder of .camera files");
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".camera") continue;
    cameras[entry.path().stem().string()] = ReadStrechaCamera(entry.path().string());
  }
  SG_CHECK(!cameras.empty(), dir, ": no .camera files");
  return cameras;
}

Reconstruction StrechaToModel(const std::map<std::string, StrechaCamera>& cameras) {
  Reconstruction model;
  uint32_t id = 0;
  for (const auto& [name, c] : cameras) {
    ++id;
    Camera camera = c.camera;
    camera.camera_id = id;
    model.cameras[id] = camera;
    ModelImage image;
    image.image_id = id;
    image.name = name;
    image.camera_id = id;
    image.cam_from_world = c.cam_from_world;
    model.images[id] = image;
  }
  return model;
}

}  // namespace sceneglue
