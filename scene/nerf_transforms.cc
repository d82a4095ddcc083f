#include "scene/nerf_transforms.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// OpenGL camera axes to COLMAP's: y and z flip (its own inverse).
const Eigen::Matrix3d kOpenGlFromColmapAxes = Eigen::Vector3d(1, -1, -1).asDiagonal();
constexpr double kRotationTolerance = 1e-4;

// `key` of `frame`, else of `top`, as a number; nullopt when neither has it.
std::optional<double> NumberOf(const json& frame, const json& top, const std::string& key, const std::string& where) {
  for (const json* j : {&frame, &top}) {
    const auto it = j->find(key);
    if (it == j->end()) continue;
    SG_CHECK(it->is_number(), where, ": '", key, "' is not a number");
    return it->get<double>();
  }
  return std::nullopt;
}

Camera CameraOf(const json& frame, const json& top, const std::string& where) {
  const auto w = NumberOf(frame, top, "w", where), h = NumberOf(frame, top, "h", where);
  SG_CHECK(w && h && *w >= 1 && *h >= 1, where, ": needs the image size 'w' and 'h'");
  std::optional<double> fx = NumberOf(frame, top, "fl_x", where), fy = NumberOf(frame, top, "fl_y", where);
  if (!fx) {
    const auto angle = NumberOf(frame, top, "camera_angle_x", where);
    SG_CHECK(angle && *angle > 0, where, ": needs 'fl_x' or 'camera_angle_x'");
    fx = 0.5 * *w / std::tan(0.5 * *angle);
  }
  if (!fy) fy = fx;
  const double cx = NumberOf(frame, top, "cx", where).value_or(0.5 * *w);
  const double cy = NumberOf(frame, top, "cy", where).value_or(0.5 * *h);
  std::vector<double> distortion;
  for (const char* key : {"k1", "k2", "p1", "p2"}) distortion.push_back(NumberOf(frame, top, key, where).value_or(0.0));
  const bool distorted = distortion != std::vector<double>(4, 0.0);
  Camera camera;
  camera.model_id = CameraModelByName(distorted ? "OPENCV" : "PINHOLE").id;
  camera.width = static_cast<uint64_t>(std::lround(*w));
  camera.height = static_cast<uint64_t>(std::lround(*h));
  camera.params = {*fx, *fy, cx, cy};
  if (distorted) camera.params.insert(camera.params.end(), distortion.begin(), distortion.end());
  camera.prior_focal_length = true;
  camera.Check(where);
  return camera;
}

Rigid3d CamFromWorldOf(const json& frame, const std::string& where) {
  const auto it = frame.find("transform_matrix");
  SG_CHECK(it != frame.end() && it->is_array() && it->size() >= 3, where, ": needs a 4x4 'transform_matrix'");
  Eigen::Matrix3d rotation;
  Eigen::Vector3d center;
  for (int r = 0; r < 3; ++r) {
    const json& row = (*it)[r];
    SG_CHECK(row.is_array() && row.size() == 4, where, ": transform_matrix row ", r, " needs 4 numbers");
    for (int c = 0; c < 4; ++c) {
      SG_CHECK(row[c].is_number(), where, ": transform_matrix[", r, "][", c, "] is not a number");
      (c < 3 ? rotation(r, c) : center(r)) = row[c].get<double>();
    }
  }
  SG_CHECK((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() < kRotationTolerance &&
               rotation.determinant() > 0,
           where, ": transform_matrix's 3x3 part is not a rotation");
  const Eigen::Matrix3d world_from_cam = rotation * kOpenGlFromColmapAxes;
  const Eigen::Quaterniond cam_from_world(world_from_cam.transpose());
  return Rigid3d(cam_from_world, -(cam_from_world.normalized() * center));
}

}  // namespace

Reconstruction ReadNerfTransforms(const std::string& path, const std::string& image_root) {
  std::ifstream file(path);
  SG_CHECK(file, path, ": cannot open");
  json top;
  try {
    top = json::parse(file);
  } catch (const json::exception& e) {
    SG_THROW(path, ": not JSON: ", e.what());
  }
  const auto frames = top.find("frames");
  SG_CHECK(frames != top.end() && frames->is_array() && !frames->empty(), path, ": no 'frames'");
  const fs::path folder = fs::absolute(fs::path(path)).parent_path();
  const fs::path root = image_root.empty() ? folder : fs::absolute(image_root);
  Reconstruction model;
  uint32_t id = 0;
  for (const json& frame : *frames) {
    ++id;
    const std::string where = path + ": frame " + std::to_string(id - 1);
    const auto file_path = frame.find("file_path");
    SG_CHECK(file_path != frame.end() && file_path->is_string(), where, ": needs a 'file_path'");
    ModelImage image;
    image.image_id = id;
    image.name = fs::relative((folder / file_path->get<std::string>()).lexically_normal(), root).generic_string();
    SG_CHECK(!image.name.empty() && image.name.rfind("..", 0) != 0, where, ": ", *file_path, " is not under ",
             root.string());
    image.cam_from_world = CamFromWorldOf(frame, where);
    // Frames with the same intrinsics (top level, or the same overrides) share one camera.
    Camera camera = CameraOf(frame, top, where);
    for (const auto& [camera_id, existing] : model.cameras) {
      if (existing.model_id == camera.model_id && existing.width == camera.width && existing.height == camera.height &&
          existing.params == camera.params) {
        camera.camera_id = camera_id;
      }
    }
    if (camera.camera_id == 0) {
      camera.camera_id = static_cast<uint32_t>(model.cameras.size() + 1);
      model.cameras[camera.camera_id] = camera;
    }
    image.camera_id = camera.camera_id;
    SG_CHECK(!model.FindImageByName(image.name), where, ": ", image.name, " appears twice");
    model.images[id] = image;
  }
  return model;
}

void WriteNerfTransforms(const Reconstruction& model, const std::string& path, const std::string& image_root_prefix) {
  SG_CHECK(!model.cameras.empty() && !model.images.empty(), path, ": a model without cameras or images");
  const Camera& camera = model.cameras.begin()->second;
  const std::string name = camera.Model().name;
  SG_CHECK(name == "PINHOLE" || name == "OPENCV", path, ": camera model ", name, " (PINHOLE or OPENCV)");
  json top = {{"w", camera.width},        {"h", camera.height},     {"fl_x", camera.params[0]},
              {"fl_y", camera.params[1]}, {"cx", camera.params[2]}, {"cy", camera.params[3]}};
  if (name == "OPENCV") {
    const char* keys[] = {"k1", "k2", "p1", "p2"};
    for (int k = 0; k < 4; ++k) top[keys[k]] = camera.params[4 + k];
  }
  json frames = json::array();
  for (const auto& [id, image] : model.images) {
    SG_CHECK(image.camera_id == camera.camera_id, path, ": image ", image.name, " has another camera");
    const Rigid3d world_from_cam = image.cam_from_world.Inverse();
    const Eigen::Matrix3d rotation = world_from_cam.rotation.toRotationMatrix() * kOpenGlFromColmapAxes;
    json matrix = json::array();
    for (int r = 0; r < 3; ++r) {
      matrix.push_back({rotation(r, 0), rotation(r, 1), rotation(r, 2), world_from_cam.translation(r)});
    }
    matrix.push_back({0.0, 0.0, 0.0, 1.0});
    frames.push_back({{"file_path", image_root_prefix + image.name}, {"transform_matrix", matrix}});
  }
  top["frames"] = frames;
  WriteTextFileAtomically(path, top.dump(2) + "\n");
}

}  // namespace sceneglue
