// Strecha et al. (CVPR 2008) ground-truth cameras, `<image>.camera` files:
// K (3 lines), radial distortion (1 line), R camera-to-world (3 lines),
// camera centre C in world (1 line), "width height". Projection
// x ~ K R^T (X - C). K is read as COLMAP's convention (the top-left pixel's
// centre at (0.5, 0.5)), unshifted: measured on fountain-P11 (offset-free SIFT,
// docs/RESULTS.md #27), mapping with K as written gives lower camera error
// against the GT (rotation 0.030 vs 0.036 deg) than K shifted by +0.5, and the
// GT pairs' epipolar distances are smallest with keypoints in COLMAP's pixels.
#pragma once

#include <map>
#include <string>

#include "scene/reconstruction.h"

namespace sceneglue {

struct StrechaCamera {
  Camera camera;  // PINHOLE, COLMAP pixel convention
  Rigid3d cam_from_world;
};

// Reads one file; throws Error naming the file and line.
StrechaCamera ReadStrechaCamera(const std::string& path);

// All `<name>.camera` files of a folder, keyed by `<name>` (e.g. "0000.jpg").
std::map<std::string, StrechaCamera> ReadStrechaCameras(const std::string& dir);

// The cameras as a COLMAP model without points (image ids in name order).
Reconstruction StrechaToModel(const std::map<std::string, StrechaCamera>& cameras);

}  // namespace sceneglue
