// Aligning a model to ground-truth cameras recovers a known similarity.
#include <gtest/gtest.h>

#include <random>

#include "eval/model_alignment.h"
#include "util/error.h"

namespace sceneglue {
namespace {

TEST(ModelAlignment, RecoversAKnownSimilarityExactly) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Sim3d model_from_gt;
  model_from_gt.scale = 0.37;
  model_from_gt.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1.3, Eigen::Vector3d(0.2, -0.5, 1).normalized()));
  model_from_gt.translation = Eigen::Vector3d(3, -2, 7);
  std::map<std::string, Rigid3d> gt;
  Reconstruction model;
  model.cameras[1] = DefaultCamera(100, 100);
  model.cameras[1].camera_id = 1;
  for (uint32_t i = 1; i <= 6; ++i) {
    // Centres on a horizontal circle (coplanar, like an orbit), tilted views.
    const double angle = 0.3 * i;
    const Eigen::Vector3d center(9 * std::cos(angle), 9 * std::sin(angle), 2.5);
    const Eigen::Quaterniond rotation(Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized()));
    const Rigid3d cam_from_world(rotation, -(rotation * center));
    gt["img" + std::to_string(i)] = cam_from_world;
    ModelImage image;
    image.image_id = i;
    image.name = "img" + std::to_string(i);
    image.camera_id = 1;
    image.cam_from_world = model_from_gt.TransformPose(cam_from_world);
    model.images[i] = image;
  }
  const ModelAlignment alignment = AlignModelToGroundTruth(model, gt);
  ASSERT_EQ(alignment.errors.size(), 6u);
  EXPECT_LT(alignment.max_position_error, 1e-9);
  EXPECT_LT(alignment.max_rotation_error_deg, 1e-6);
  EXPECT_NEAR(alignment.gt_from_model.scale, 1 / 0.37, 1e-9);
  // A wrong orientation of one camera shows up in its rotation error only.
  model.images[2].cam_from_world.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())) * model.images[2].cam_from_world.rotation;
  model.images[2].cam_from_world.translation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())) * model.images[2].cam_from_world.translation;
  const ModelAlignment perturbed = AlignModelToGroundTruth(model, gt);
  EXPECT_NEAR(perturbed.max_rotation_error_deg, 0.1 * 180 / M_PI, 1e-6);
  EXPECT_LT(perturbed.max_position_error, 1e-9);
  model.images.erase(3);
  model.images.erase(4);
  model.images.erase(5);
  model.images.erase(6);
  EXPECT_THROW(AlignModelToGroundTruth(model, gt), Error);
}

}  // namespace
}  // namespace sceneglue
