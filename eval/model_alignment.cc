#include "eval/model_alignment.h"

#include <algorithm>

#include "util/error.h"
#include "util/statistics.h"

namespace sceneglue {
namespace {}  // namespace

ModelAlignment AlignModelToGroundTruth(const Reconstruction& model,
                                       const std::map<std::string, Rigid3d>& gt_cam_from_world) {
  ModelAlignment alignment;
  alignment.num_gt_images = gt_cam_from_world.size();
  std::vector<const ModelImage*> common;
  std::vector<Eigen::Vector3d> model_centers, gt_centers;
  for (const auto& [id, image] : model.images) {
    const auto gt = gt_cam_from_world.find(image.name);
    if (gt == gt_cam_from_world.end()) continue;
    common.push_back(&image);
    model_centers.push_back(CameraCenterInWorld(image.cam_from_world));
    gt_centers.push_back(CameraCenterInWorld(gt->second));
  }
  SG_CHECK(common.size() >= 3, "model alignment: ", common.size(),
           " registered images have ground truth; at least 3 are needed");
  alignment.gt_from_model = EstimateSim3d(model_centers, gt_centers);
  std::vector<double> positions, rotations;
  for (size_t k = 0; k < common.size(); ++k) {
    const Rigid3d aligned = alignment.gt_from_model.TransformPose(common[k]->cam_from_world);
    const Rigid3d& gt = gt_cam_from_world.at(common[k]->name);
    CameraError error;
    error.name = common[k]->name;
    error.position_error = (CameraCenterInWorld(aligned) - CameraCenterInWorld(gt)).norm();
    error.rotation_error_deg = RotationDifferenceDegrees(aligned.rotation, gt.rotation);
    positions.push_back(error.position_error);
    rotations.push_back(error.rotation_error_deg);
    alignment.errors.push_back(error);
  }
  alignment.max_position_error = *std::max_element(positions.begin(), positions.end());
  alignment.max_rotation_error_deg = *std::max_element(rotations.begin(), rotations.end());
  alignment.median_position_error = Median(positions);
  alignment.median_rotation_error_deg = Median(rotations);
  return alignment;
}

}  // namespace sceneglue
