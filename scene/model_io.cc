#include "scene/model_io.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "scene/model_io_rigs.h"
#include "scene/model_io_utils.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using internal::ByteReader;
using internal::ByteWriter;
using internal::ForEachTextLine;

void ReadCamerasBinary(const std::string& path, Reconstruction& model) {
  ByteReader in(ReadFileBytes(path), path);
  const uint64_t count = in.ReadCount(24);
  for (uint64_t i = 0; i < count; ++i) {
    Camera camera;
    camera.camera_id = in.Read<uint32_t>();
    camera.model_id = in.Read<int32_t>();
    camera.width = in.Read<uint64_t>();
    camera.height = in.Read<uint64_t>();
    try {
      camera.params.resize(CameraModelById(camera.model_id).num_params);
    } catch (const Error& e) {
      SG_THROW(path, ": camera ", camera.camera_id, ": ", e.what());
    }
    for (double& p : camera.params) p = in.Read<double>();
    camera.prior_focal_length = true;
    model.cameras[camera.camera_id] = camera;
  }
  SG_CHECK(in.AtEnd(), path, ": trailing bytes after ", count, " cameras");
}

void ReadImagesBinary(const std::string& path, Reconstruction& model) {
  ByteReader in(ReadFileBytes(path), path);
  const uint64_t count = in.ReadCount(73);
  for (uint64_t i = 0; i < count; ++i) {
    ModelImage image;
    image.image_id = in.Read<uint32_t>();
    std::array<double, 4> wxyz;
    for (double& v : wxyz) v = in.Read<double>();
    Eigen::Vector3d t;
    for (int k = 0; k < 3; ++k) t[k] = in.Read<double>();
    image.cam_from_world = Rigid3d(QuaternionFromWxyz(wxyz), t);
    image.camera_id = in.Read<uint32_t>();
    image.name = in.ReadString();
    const uint64_t num_points = in.ReadCount(24);
    image.points2D.resize(num_points);
    image.point3D_ids.resize(num_points);
    for (uint64_t k = 0; k < num_points; ++k) {
      image.points2D[k].x() = in.Read<double>();
      image.points2D[k].y() = in.Read<double>();
      image.point3D_ids[k] = in.Read<uint64_t>();
    }
    model.images[image.image_id] = std::move(image);
  }
  SG_CHECK(in.AtEnd(), path, ": trailing bytes after ", count, " images");
}

void ReadPointsBinary(const std::string& path, Reconstruction& model) {
  ByteReader in(ReadFileBytes(path), path);
  const uint64_t count = in.ReadCount(51);
  for (uint64_t i = 0; i < count; ++i) {
    const uint64_t id = in.Read<uint64_t>();
    ModelPoint3D point;
    for (int k = 0; k < 3; ++k) point.xyz[k] = in.Read<double>();
    for (int k = 0; k < 3; ++k) point.color[k] = in.Read<uint8_t>();
    point.error = in.Read<double>();
    const uint64_t length = in.ReadCount(8);
    point.track.resize(length);
    for (TrackElement& element : point.track) {
      element.image_id = in.Read<uint32_t>();
      element.point2D_idx = in.Read<uint32_t>();
    }
    model.points3D[id] = std::move(point);
  }
  SG_CHECK(in.AtEnd(), path, ": trailing bytes after ", count, " points");
}

void ReadCamerasText(const std::string& path, Reconstruction& model) {
  ForEachTextLine(path, [&](std::istringstream& in, size_t& line, std::ifstream&) {
    Camera camera;
    std::string model_name;
    SG_CHECK(in >> camera.camera_id >> model_name >> camera.width >> camera.height, path, ":", line,
             ": expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]'");
    camera.model_id = CameraModelByName(model_name).id;
    double p;
    while (in >> p) camera.params.push_back(p);
    camera.prior_focal_length = true;
    camera.Check(path + ":" + std::to_string(line));
    model.cameras[camera.camera_id] = camera;
  });
}

void ReadImagesText(const std::string& path, Reconstruction& model) {
  ForEachTextLine(path, [&](std::istringstream& in, size_t& line, std::ifstream& file) {
    ModelImage image;
    std::array<double, 4> wxyz;
    Eigen::Vector3d t;
    SG_CHECK(in >> image.image_id >> wxyz[0] >> wxyz[1] >> wxyz[2] >> wxyz[3] >> t[0] >> t[1] >> t[2] >>
                 image.camera_id >> image.name,
             path, ":", line, ": expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'");
    image.cam_from_world = Rigid3d(QuaternionFromWxyz(wxyz), t);
    // The points line follows directly (it may be empty).
    std::string points_line;
    ++line;
    SG_CHECK(static_cast<bool>(std::getline(file, points_line)), path, ":", line,
             ": missing the POINTS2D line of image ", image.image_id);
    std::istringstream points(points_line);
    double x, y;
    int64_t point3D_id;
    while (points >> x >> y >> point3D_id) {
      image.points2D.emplace_back(x, y);
      image.point3D_ids.push_back(point3D_id < 0 ? kInvalidPoint3DId : static_cast<uint64_t>(point3D_id));
    }
    SG_CHECK(points.eof(), path, ":", line, ": malformed POINTS2D line (expected 'X Y POINT3D_ID' triples)");
    model.images[image.image_id] = std::move(image);
  });
}

void ReadPointsText(const std::string& path, Reconstruction& model) {
  ForEachTextLine(path, [&](std::istringstream& in, size_t& line, std::ifstream&) {
    uint64_t id;
    ModelPoint3D point;
    int r, g, b;
    SG_CHECK(in >> id >> point.xyz[0] >> point.xyz[1] >> point.xyz[2] >> r >> g >> b >> point.error, path, ":", line,
             ": expected 'POINT3D_ID X Y Z R G B ERROR TRACK[]'");
    point.color[0] = static_cast<uint8_t>(r);
    point.color[1] = static_cast<uint8_t>(g);
    point.color[2] = static_cast<uint8_t>(b);
    TrackElement element;
    while (in >> element.image_id >> element.point2D_idx) point.track.push_back(element);
    SG_CHECK(in.eof(), path, ":", line, ": malformed track");
    model.points3D[id] = std::move(point);
  });
}

std::string Join(const std::string& dir, const std::string& file) { return (fs::path(dir) / file).string(); }

}  // namespace

bool IsModelDir(const std::string& dir) {
  for (const char* ext : {".bin", ".txt"}) {
    bool all = true;
    for (const char* name : {"cameras", "images", "points3D"})
      all = all && fs::exists(Join(dir, name + std::string(ext)));
    if (all) return true;
  }
  return false;
}

// rigs + frames (3.12+) are read when both exist; one without the other is an error.
static void ReadRigsAndFrames(const std::string& dir, const std::string& ext, Reconstruction& model) {
  const std::string rigs = Join(dir, "rigs" + ext), frames = Join(dir, "frames" + ext);
  if (!fs::exists(rigs) && !fs::exists(frames)) return;
  SG_CHECK(fs::exists(rigs) && fs::exists(frames), dir, ": has ", fs::exists(rigs) ? rigs : frames, " but not ",
           fs::exists(rigs) ? frames : rigs, " (a COLMAP 3.12+ model has both)");
  if (ext == ".bin") {
    internal::ReadRigsBinary(rigs, model);
    internal::ReadFramesBinary(frames, model);
  } else {
    internal::ReadRigsText(rigs, model);
    internal::ReadFramesText(frames, model);
  }
}

Reconstruction ReadModel(const std::string& dir) {
  Reconstruction model;
  if (fs::exists(Join(dir, "cameras.bin"))) {
    ReadRigsAndFrames(dir, ".bin", model);
    ReadCamerasBinary(Join(dir, "cameras.bin"), model);
    ReadImagesBinary(Join(dir, "images.bin"), model);
    ReadPointsBinary(Join(dir, "points3D.bin"), model);
  } else {
    SG_CHECK(fs::exists(Join(dir, "cameras.txt")), dir, ": not a COLMAP model (no cameras.bin or cameras.txt)");
    ReadRigsAndFrames(dir, ".txt", model);
    ReadCamerasText(Join(dir, "cameras.txt"), model);
    ReadImagesText(Join(dir, "images.txt"), model);
    ReadPointsText(Join(dir, "points3D.txt"), model);
  }
  model.Check(dir);
  return model;
}

void WriteModel(const Reconstruction& model, const std::string& dir, ModelFormat format) {
  model.Check("model to write into " + dir);
  fs::create_directories(dir);
  if (format == ModelFormat::kBinary) {
    ByteWriter cameras;
    cameras.Write<uint64_t>(model.cameras.size());
    for (const auto& [id, camera] : model.cameras) {
      cameras.Write<uint32_t>(id);
      cameras.Write<int32_t>(camera.model_id);
      cameras.Write<uint64_t>(camera.width);
      cameras.Write<uint64_t>(camera.height);
      for (double p : camera.params) cameras.Write<double>(p);
    }
    ByteWriter images;
    images.Write<uint64_t>(model.images.size());
    for (const auto& [id, image] : model.images) {
      images.Write<uint32_t>(id);
      for (double v : QuaternionToWxyz(image.cam_from_world.rotation)) images.Write<double>(v);
      for (int k = 0; k < 3; ++k) images.Write<double>(image.cam_from_world.translation[k]);
      images.Write<uint32_t>(image.camera_id);
      images.WriteString(image.name);
      images.Write<uint64_t>(image.points2D.size());
      for (size_t k = 0; k < image.points2D.size(); ++k) {
        images.Write<double>(image.points2D[k].x());
        images.Write<double>(image.points2D[k].y());
        images.Write<uint64_t>(image.point3D_ids[k]);
      }
    }
    ByteWriter points;
    points.Write<uint64_t>(model.points3D.size());
    for (const auto& [id, point] : model.points3D) {
      points.Write<uint64_t>(id);
      for (int k = 0; k < 3; ++k) points.Write<double>(point.xyz[k]);
      for (int k = 0; k < 3; ++k) points.Write<uint8_t>(point.color[k]);
      points.Write<double>(point.error);
      points.Write<uint64_t>(point.track.size());
      for (const TrackElement& element : point.track) {
        points.Write<uint32_t>(element.image_id);
        points.Write<uint32_t>(element.point2D_idx);
      }
    }
    if (model.HasRigsAndFrames()) {
      WriteFileAtomically(Join(dir, "rigs.bin"), internal::RigsBinary(model));
      WriteFileAtomically(Join(dir, "frames.bin"), internal::FramesBinary(model));
    }
    WriteFileAtomically(Join(dir, "cameras.bin"), cameras.Bytes());
    WriteFileAtomically(Join(dir, "images.bin"), images.Bytes());
    WriteFileAtomically(Join(dir, "points3D.bin"), points.Bytes());
    return;
  }
  std::ostringstream cameras, images, points;
  for (std::ostringstream* s : {&cameras, &images, &points}) *s << std::setprecision(17);
  cameras << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          << "# Number of cameras: " << model.cameras.size() << "\n";
  for (const auto& [id, camera] : model.cameras) {
    cameras << id << " " << camera.Model().name << " " << camera.width << " " << camera.height;
    for (double p : camera.params) cameras << " " << p;
    cameras << "\n";
  }
  images << "# Image list with two lines of data per image:\n"
         << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
         << "# Number of images: " << model.images.size() << "\n";
  for (const auto& [id, image] : model.images) {
    images << id;
    for (double v : QuaternionToWxyz(image.cam_from_world.rotation)) images << " " << v;
    for (int k = 0; k < 3; ++k) images << " " << image.cam_from_world.translation[k];
    images << " " << image.camera_id << " " << image.name << "\n";
    for (size_t k = 0; k < image.points2D.size(); ++k) {
      images << (k ? " " : "") << image.points2D[k].x() << " " << image.points2D[k].y() << " "
             << (image.point3D_ids[k] == kInvalidPoint3DId ? -1 : static_cast<int64_t>(image.point3D_ids[k]));
    }
    images << "\n";
  }
  points << "# 3D point list with one line of data per point:\n"
         << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
         << "# Number of points: " << model.points3D.size() << "\n";
  for (const auto& [id, point] : model.points3D) {
    points << id << " " << point.xyz[0] << " " << point.xyz[1] << " " << point.xyz[2];
    for (int k = 0; k < 3; ++k) points << " " << static_cast<int>(point.color[k]);
    points << " " << point.error;
    for (const TrackElement& element : point.track) points << " " << element.image_id << " " << element.point2D_idx;
    points << "\n";
  }
  if (model.HasRigsAndFrames()) {
    WriteTextFileAtomically(Join(dir, "rigs.txt"), internal::RigsText(model));
    WriteTextFileAtomically(Join(dir, "frames.txt"), internal::FramesText(model));
  }
  WriteTextFileAtomically(Join(dir, "cameras.txt"), cameras.str());
  WriteTextFileAtomically(Join(dir, "images.txt"), images.str());
  WriteTextFileAtomically(Join(dir, "points3D.txt"), points.str());
}

}  // namespace sceneglue
