// Real multi-view training pairs labelled by a reconstruction made with a
// classic matcher (COLMAP's SIFT or `sfm --matcher nn`), so the labels do not
// inherit the learned model's mistakes. Torch-free.
//
// Per pair and per kept keypoint (the image's strongest `num_keypoints`, what
// an extraction with that budget keeps):
//   match      both keypoints observe the same 3D point;
//   unmatched  the geometry rules a partner out: the keypoint's depth
//              (triangulated, or interpolated from triangulated neighbours, or
//              unknown: the whole ray) projects outside the other image, or no
//              kept keypoint of the other image lies near the projection of its
//              depth range (occluded or not detected there);
//   ignored    everything else (a partner is possible but not in the tracks):
//              left out of the loss.
// Thresholds are in pixels of the network's canonical frame (the image scaled
// so its long side is `canonical_long_side`), as the homography labels are.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features/image_features.h"
#include "scene/covisibility.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct RealPairLabelOptions {
  int num_keypoints = 512;             // kept per image, strongest score first
  int min_shared_points = 8;           // pairs observing fewer common 3D points are not made (30 before 2026-12-25)
  double canonical_long_side = 640;    // the training frame's long side (thresholds below are in its pixels)
  double unmatched_distance_px = 5.0;  // no kept keypoint this close to the projected depth range: unmatched
  // Keypoints outside common tracks whose depths (triangulated or
  // interpolated) project onto each other, mutually nearest and within this,
  // are matches too (the homography labels' rule); 0: tracks only.
  double reprojection_match_px = 3.0;
  double max_point_error_px = 2.0;  // 3D points reprojecting worse (image pixels) label nothing
  // Depth of a keypoint without a 3D point: the median of the triangulated
  // keypoints (and of the view's depth_image observations) within this
  // radius (canonical pixels), when at least
  // min_depth_neighbours agree within max_depth_spread (max/min - 1).
  double depth_neighbour_radius_px = 12.0;
  int min_depth_neighbours = 3;
  double max_depth_spread = 0.1;
  // Depth ranges searched for a partner: triangulated d(1 -/+ u), interpolated
  // d(1 -/+ u_interp); unknown depth: the image's triangulated depth range
  // widened by unknown_depth_factor on both sides.
  double triangulated_depth_uncertainty = 0.02;
  double interpolated_depth_uncertainty = 0.15;
  double unknown_depth_factor = 2.0;
  int depth_samples = 16;  // points along a depth range (the projected polyline's vertices)

  void Check() const;
};

// Where a kept keypoint's label came from (for the label-quality report).
enum class RealLabelSource : uint8_t {
  kTrack = 0,                  // match: same 3D point
  kReprojection = 6,           // match: depths project onto each other (mutual nearest, within reprojection_match_px)
  kOutOfView = 1,              // unmatched: the depth range projects outside the other image / behind it
  kNoPartnerTriangulated = 2,  // unmatched: triangulated depth, no kept keypoint near its projection
  kNoPartnerInterpolated = 3,  // unmatched: interpolated depth
  kNoPartnerUnknownDepth = 4,  // unmatched: no keypoint near the whole epipolar segment
  kIgnored = 5,
};

struct RealPairLabels {
  std::string name0, name1;
  // Kept keypoints as indices into each image's features, strongest first.
  std::vector<int> keypoints0, keypoints1;
  std::vector<int32_t> matches0, matches1;  // index into the other kept list, kGtUnmatched or kGtIgnored
  std::vector<uint8_t> in_view0, in_view1;  // 1: the keypoint's depth projects inside the other image
  std::vector<RealLabelSource> source0, source1;
  int num_shared_points = 0;  // 3D points both images observe (all keypoints)

  size_t NumMatches() const;
  size_t NumUnmatched0() const;
};

// One registered image with its features: the model's points2D must be the
// features' first keypoints in the same order (what `sfm` and `colmap-match`
// import); keypoints after them (a random top-up) have no 3D point.
struct RealPairView {
  const ModelImage* image = nullptr;
  const Camera* camera = nullptr;
  const ImageFeatures* features = nullptr;
  // Optional: the same image as the model registered it from other features
  // (before training/keypoint_attachment.h gave its points to `features`):
  // its observed 3D points also give depths to interpolate from.
  const ModelImage* depth_image = nullptr;
};

// Throws Error naming the image when its features and points2D disagree in
// position, it has fewer keypoints than points2D, or its camera model has no
// projection.
void CheckRealPairView(const RealPairView& view);

// Labels one pair. Needs >= num_keypoints keypoints in both images.
RealPairLabels LabelRealPair(const Reconstruction& model, const RealPairView& view0, const RealPairView& view1,
                             const RealPairLabelOptions& options);

// The strongest `count` keypoint indices (ties by index), strongest first.
std::vector<int> StrongestKeypoints(const ImageFeatures& features, int count);

}  // namespace sceneglue
