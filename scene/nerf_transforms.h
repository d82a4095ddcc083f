// NeRF / instant-ngp `transforms.json` cameras (the layout colmap2nerf
// writes): per frame a `file_path` and a `transform_matrix`, the 4x4
// camera-to-world in OpenGL camera axes (x right, y up, z backwards); the
// intrinsics `w h fl_x fl_y cx cy` (or `camera_angle_x` for the focal) and
// OpenCV distortion `k1 k2 p1 p2`, at the top level or overridden per frame.
//
// The one place these axes meet COLMAP's (x right, y down, z forward):
// world_from_cam(COLMAP) = transform_matrix * diag(1, -1, -1). cx, cy are
// COLMAP's pixels (colmap2nerf copies COLMAP's values). The world frame is
// whatever the file uses (colmap2nerf re-orients and re-scales it): compare
// through a similarity alignment, as `eval model` does.
#pragma once

#include <string>

#include "scene/reconstruction.h"

namespace sceneglue {

// The cameras as a model without points: image names are the frames'
// file_path resolved against the file's folder and made relative to
// `image_root` (empty: the file's folder). One camera per distinct set of
// intrinsics (a frame's own keys override the top level's). Throws Error
// naming the file, the frame and the key.
Reconstruction ReadNerfTransforms(const std::string& path, const std::string& image_root = "");

// A model's images and cameras (PINHOLE or OPENCV, one camera for all) as a
// transforms.json whose file_path is "<image_root_prefix><name>".
void WriteNerfTransforms(const Reconstruction& model, const std::string& path, const std::string& image_root_prefix);

}  // namespace sceneglue
