// Labels for keypoints a reconstruction was not built from: each 3D point a
// registered image observes is attached to the nearest keypoint of another
// extraction of that image (e.g. the budget and size users match at: 2,048
// SIFT at 1,024 px) within a radius of the point's observation. The result is
// a model image whose points2D are exactly those keypoints, so the real-pair
// labels (training/real_pair_labels.h) see them as the model's own; tracks
// through other views keep connecting wide pairs. Torch-free.
#pragma once

#include <cstddef>

#include "features/image_features.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct AttachedModelImage {
  ModelImage image;         // points2D = the features' keypoints (COLMAP convention)
  size_t num_observed = 0;  // 3D points the original image observes
  size_t num_attached = 0;  // of them, given to a keypoint
};

// One point per keypoint and one keypoint per point: the closest pairs win
// (ties by keypoint index). radius_px is in image pixels; needs > 0.
AttachedModelImage AttachModelPoints(const ModelImage& image, const ImageFeatures& features, double radius_px);

}  // namespace sceneglue
