#include "scene/reconstruction.h"

#include <set>

#include "util/error.h"

namespace sceneglue {

void Reconstruction::Check(const std::string& what) const {
  for (const auto& [id, image] : images) {
    SG_CHECK(cameras.count(image.camera_id), what, ": image ", id, " (", image.name, ") uses missing camera ",
             image.camera_id);
    SG_CHECK(image.points2D.size() == image.point3D_ids.size(), what, ": image ", id, " point arrays disagree");
    for (uint64_t point3D_id : image.point3D_ids) {
      SG_CHECK(point3D_id == kInvalidPoint3DId || points3D.count(point3D_id), what, ": image ", id,
               " observes missing point ", point3D_id);
    }
  }
  for (const auto& [id, point] : points3D) {
    for (const TrackElement& element : point.track) {
      const auto image = images.find(element.image_id);
      SG_CHECK(image != images.end(), what, ": point ", id, " track names missing image ", element.image_id);
      SG_CHECK(element.point2D_idx < image->second.points2D.size(), what, ": point ", id, " track names point2D ",
               element.point2D_idx, " of image ", element.image_id, " which has ", image->second.points2D.size());
      SG_CHECK(image->second.point3D_ids[element.point2D_idx] == id, what, ": point ", id, " and image ",
               element.image_id, " disagree on point2D ", element.point2D_idx);
    }
  }
  SG_CHECK(rigs.empty() == frames.empty() || images.empty(), what, ": has ", rigs.size(), " rigs but ", frames.size(),
           " frames (a 3.12+ model has both)");
  for (const auto& [id, frame] : frames) {
    SG_CHECK(rigs.count(frame.rig_id), what, ": frame ", id, " names missing rig ", frame.rig_id);
  }
  if (HasRigsAndFrames()) {
    // Every registered image belongs to a frame, as COLMAP 3.12+ requires.
    std::set<uint64_t> framed;
    for (const auto& [id, frame] : frames) {
      for (const FrameDataId& data : frame.data_ids) {
        if (data.sensor.type == kSensorCamera) framed.insert(data.data_id);
      }
    }
    for (const auto& [id, image] : images) {
      SG_CHECK(framed.count(id), what, ": image ", id, " (", image.name, ") is in no frame");
    }
  }
}

Reconstruction WithoutRigsAndFrames(Reconstruction model) {
  model.rigs.clear();
  model.frames.clear();
  return model;
}

void AddTrivialRigsAndFrames(Reconstruction& model) {
  model.rigs.clear();
  model.frames.clear();
  for (const auto& [id, camera] : model.cameras) {
    ModelRig rig;
    rig.rig_id = id;
    rig.has_ref_sensor = true;
    rig.ref_sensor = {kSensorCamera, id};
    model.rigs[id] = rig;
  }
  for (const auto& [id, image] : model.images) {
    ModelFrame frame;
    frame.frame_id = id;
    frame.rig_id = image.camera_id;
    frame.rig_from_world = image.cam_from_world;
    frame.data_ids.push_back({{kSensorCamera, image.camera_id}, id});
    model.frames[id] = frame;
  }
}

const ModelImage* Reconstruction::FindImageByName(const std::string& name) const {
  for (const auto& [id, image] : images) {
    if (image.name == name) return &image;
  }
  return nullptr;
}

ModelStatistics ComputeModelStatistics(const Reconstruction& reconstruction) {
  ModelStatistics stats;
  stats.num_cameras = reconstruction.cameras.size();
  stats.num_registered_images = reconstruction.images.size();
  stats.num_points3D = reconstruction.points3D.size();
  double error_sum = 0;
  size_t num_errors = 0;
  for (const auto& [id, point] : reconstruction.points3D) {
    stats.num_observations += point.track.size();
    if (point.error >= 0) {
      error_sum += point.error;
      ++num_errors;
    }
  }
  if (stats.num_points3D > 0)
    stats.mean_track_length = static_cast<double>(stats.num_observations) / stats.num_points3D;
  if (stats.num_registered_images > 0) {
    stats.mean_observations_per_image = static_cast<double>(stats.num_observations) / stats.num_registered_images;
  }
  if (num_errors > 0) stats.mean_reprojection_error = error_sum / num_errors;
  return stats;
}

double ComputeReprojectionError(const Reconstruction& reconstruction) {
  double point_error_sum = 0;
  size_t num_points = 0;
  for (const auto& [id, point] : reconstruction.points3D) {
    double sum = 0;
    size_t count = 0;
    for (const TrackElement& element : point.track) {
      const ModelImage& image = reconstruction.images.at(element.image_id);
      const Camera& camera = reconstruction.cameras.at(image.camera_id);
      if (!CameraModelSupportsProjection(camera.model_id)) continue;
      const Eigen::Vector3d in_camera = image.cam_from_world * point.xyz;
      if (in_camera.z() <= 0) continue;
      sum += (ProjectToImage(camera, in_camera) - image.points2D[element.point2D_idx]).norm();
      ++count;
    }
    if (count == 0) continue;
    point_error_sum += sum / count;  // per point first, as COLMAP's stored error
    ++num_points;
  }
  return num_points == 0 ? 0.0 : point_error_sum / num_points;
}

}  // namespace sceneglue
