// A sparse COLMAP model in memory: cameras, registered images with their
// cam_from_world poses and 2D points, and 3D points with tracks.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colmap_bridge/camera_models.h"
#include "geometry/rigid3d.h"

namespace sceneglue {

constexpr uint64_t kInvalidPoint3DId = std::numeric_limits<uint64_t>::max();

struct ModelImage {
  uint32_t image_id = 0;
  std::string name;
  uint32_t camera_id = 0;
  Rigid3d cam_from_world;
  std::vector<Eigen::Vector2d> points2D;  // COLMAP pixel convention
  std::vector<uint64_t> point3D_ids;      // kInvalidPoint3DId where none

  size_t NumPoints3D() const;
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

struct Reconstruction {
  std::map<uint32_t, Camera> cameras;
  std::map<uint32_t, ModelImage> images;
  std::map<uint64_t, ModelPoint3D> points3D;

  // Throws Error when an image names a missing camera, a track names a missing
  // image/point2D, or the two sides of a track disagree.
  void Check(const std::string& what) const;
  const ModelImage* FindImageByName(const std::string& name) const;
};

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
