// A sparse COLMAP model in memory: cameras, registered images with their
// cam_from_world poses and 2D points, and 3D points with tracks.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3d.h"
#include "scene/camera_models.h"

namespace sceneglue {

constexpr uint64_t kInvalidPoint3DId = std::numeric_limits<uint64_t>::max();

struct ModelImage {
  uint32_t image_id = 0;
  std::string name;
  uint32_t camera_id = 0;
  Rigid3d cam_from_world;
  std::vector<Eigen::Vector2d> points2D;  // COLMAP pixel convention
  std::vector<uint64_t> point3D_ids;      // kInvalidPoint3DId where none
};

struct TrackElement {
  uint32_t image_id = 0;
  uint32_t point2D_idx = 0;
};

struct ModelPoint3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  uint8_t color[3] = {0, 0, 0};
  double error = -1.0;  // mean reprojection error in pixels; < 0 when unknown
  std::vector<TrackElement> track;
};

// Rigs and frames of COLMAP >= 3.12 models (rigs.bin / frames.bin). A 3.8
// model has none; a plain image collection has one trivial rig per camera and
// one frame per image. Sensor types: -1 invalid, 0 camera, 1 IMU.
struct SensorId {
  int type = 0;
  uint32_t id = 0;
  bool operator==(const SensorId& o) const { return type == o.type && id == o.id; }
};

struct RigSensor {
  SensorId sensor;
  bool has_pose = false;
  Rigid3d sensor_from_rig;  // meaningful when has_pose
};

struct ModelRig {
  uint32_t rig_id = 0;
  bool has_ref_sensor = false;
  SensorId ref_sensor;
  std::vector<RigSensor> sensors;  // non-reference sensors, in file order
};

struct FrameDataId {
  SensorId sensor;
  uint64_t data_id = 0;  // the image id for camera sensors
};

struct ModelFrame {
  uint32_t frame_id = 0;
  uint32_t rig_id = 0;
  Rigid3d rig_from_world;
  std::vector<FrameDataId> data_ids;  // in file order
};

struct Reconstruction {
  std::map<uint32_t, Camera> cameras;
  std::map<uint32_t, ModelImage> images;
  std::map<uint64_t, ModelPoint3D> points3D;
  std::map<uint32_t, ModelRig> rigs;      // empty for a 3.8 model
  std::map<uint32_t, ModelFrame> frames;  // empty for a 3.8 model

  // The 3.12+ layout (rigs.bin and frames.bin beside the other files).
  bool HasRigsAndFrames() const { return !rigs.empty() || !frames.empty(); }

  // Throws Error when an image names a missing camera, a track names a missing
  // image/point2D, or the two sides of a track disagree.
  void Check(const std::string& what) const;
  const ModelImage* FindImageByName(const std::string& name) const;
};

// The same model in the 3.8 layout (no rigs and frames), e.g. for the
// installed COLMAP 3.8's point_triangulator.
Reconstruction WithoutRigsAndFrames(Reconstruction model);
// Replaces rigs and frames by COLMAP's trivial ones: rig i = camera i as its
// reference sensor, frame i = image i with the image's pose.
void AddTrivialRigsAndFrames(Reconstruction& model);

// What `colmap model_analyzer` prints, computed by us.
struct ModelStatistics {
  size_t num_cameras = 0;
  size_t num_registered_images = 0;
  size_t num_points3D = 0;
  size_t num_observations = 0;
  double mean_track_length = 0;
  double mean_observations_per_image = 0;
  double mean_reprojection_error = 0;  // mean of the points' stored errors (as COLMAP)
};
ModelStatistics ComputeModelStatistics(const Reconstruction& reconstruction);

// Mean reprojection error recomputed from the geometry (cameras, poses,
// points), in pixels; only over cameras with a supported projection.
double ComputeReprojectionError(const Reconstruction& reconstruction);

}  // namespace sceneglue
