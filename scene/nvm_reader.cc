#include "scene/nvm_reader.h"

#include <fstream>
#include <sstream>

#include "util/error.h"

namespace sceneglue {

Reconstruction ReadNvmModel(const std::string& path, const std::map<std::string, Camera>& intrinsics) {
  std::ifstream file(path);
  SG_CHECK(file, path, ": cannot open the NVM file");
  size_t number = 0;
  std::string line;
  // Next non-empty line as a stream.
  auto next = [&](std::istringstream& in) {
    while (std::getline(file, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") != std::string::npos) {
        in.clear();
        in.str(line);
        return true;
      }
    }
    return false;
  };
  std::istringstream in;
  SG_CHECK(next(in) && line.rfind("NVM_V3", 0) == 0, path, ":", number, ": not an NVM_V3 file");
  size_t num_cameras = 0;
  SG_CHECK(next(in) && (in >> num_cameras), path, ":", number, ": expected the number of cameras");
  Reconstruction model;
  for (size_t i = 0; i < num_cameras; ++i) {
    std::string name;
    double focal;
    std::array<double, 4> q;
    Eigen::Vector3d center;
    SG_CHECK(next(in) && (in >> name >> focal >> q[0] >> q[1] >> q[2] >> q[3] >> center[0] >> center[1] >> center[2]),
             path, ":", number, ": expected 'name focal qw qx qy qz cx cy cz radial 0'");
    const auto camera = intrinsics.find(name);
    SG_CHECK(camera != intrinsics.end(), path, ":", number, ": image ", name, " has no intrinsics in the list");
    const uint32_t id = static_cast<uint32_t>(i + 1);
    Camera c = camera->second;
    c.camera_id = id;
    model.cameras[id] = c;
    ModelImage image;
    image.image_id = id;
    image.name = name;
    image.camera_id = id;
    const Eigen::Quaterniond rotation = QuaternionFromWxyz(q);
    image.cam_from_world = Rigid3d(rotation, -(rotation * center));
    model.images[id] = image;
  }
  size_t num_points = 0;
  if (next(in) && (in >> num_points)) {
    for (uint64_t p = 0; p < num_points; ++p) {
      ModelPoint3D point;
      int r, g, b;
      size_t n;
      SG_CHECK(next(in) && (in >> point.xyz[0] >> point.xyz[1] >> point.xyz[2] >> r >> g >> b >> n), path, ":", number,
               ": expected 'X Y Z R G B n measurements'");
      point.color[0] = static_cast<uint8_t>(r);
      point.color[1] = static_cast<uint8_t>(g);
      point.color[2] = static_cast<uint8_t>(b);
      const uint64_t point_id = p + 1;
      for (size_t k = 0; k < n; ++k) {
        size_t image_index, feature;
        double x, y;
        SG_CHECK(in >> image_index >> feature >> x >> y, path, ":", number, ": measurement ", k + 1, " incomplete");
        SG_CHECK(image_index < num_cameras, path, ":", number, ": image index ", image_index, " >= ", num_cameras);
        ModelImage& image = model.images.at(static_cast<uint32_t>(image_index + 1));
        const Camera& camera = model.cameras.at(image.camera_id);
        point.track.push_back({image.image_id, static_cast<uint32_t>(image.points2D.size())});
        image.points2D.emplace_back(x + camera.width / 2.0, y + camera.height / 2.0);
        image.point3D_ids.push_back(point_id);
      }
      model.points3D[point_id] = std::move(point);
    }
  }
  model.Check(path);
  return model;
}

}  // namespace sceneglue
