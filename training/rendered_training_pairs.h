// Non-planar training pairs: a 3D scene (ground, walls at two depths, boxes,
// thin occluders in front) textured with training photos, rendered from two
// cameras with a wide baseline. Ground truth comes from exact ray-cast depth:
// a keypoint of one view is labelled visible when its 3D point projects into
// the other view and is the nearest surface there (an occlusion test), so a
// visibility label of 0 means "occluded or out of view" — the situation the
// Visibility Transformer exists for, which planar pairs barely contain.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "geometry/rigid3d.h"
#include "synthetic/rendered_scene.h"
#include "training/training_pairs.h"

namespace sceneglue {

// What the occlusion test found for the keypoints of view 0.
struct RenderedPairStats {
  int num_visible = 0;      // project into view 1 and are the nearest surface there
  int num_occluded = 0;     // project into view 1 but something is in front
  int num_out_of_view = 0;  // behind camera 1, outside its image, or on no surface (sky)
};

struct RenderedTrainingPair {
  TrainingPair pair;  // pair.h is the identity (unused: the ground truth is per keypoint)
  PinholeIntrinsics intrinsics0, intrinsics1;
  Rigid3d cam0_from_world, cam1_from_world;
  RenderedPairStats stats;
};

// Photos textured onto one scene by the trainer's and the evaluation's pairs.
constexpr int kPhotosPerRenderedScene = 4;

// `photos`: prepared training images (options.width x options.height, 8-bit
// gray), at least one; faces take random crops of them. Everything random
// derives from `seed`.
RenderedTrainingPair GenerateRenderedTrainingPair(const std::vector<cv::Mat>& photos,
                                                  const TrainingPairOptions& options, uint64_t seed);

}  // namespace sceneglue
