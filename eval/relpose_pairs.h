// Ground-truth pair files for relative-pose evaluation, in SuperGlue's layout:
// one pair per line, 38 whitespace-separated columns
//   name0 name1 rot0 rot1 K0(9, row-major) K1(9) T_0to1(16, row-major 4x4)
// T_0to1 = cam1_from_world * world_from_cam0 maps points in camera 0 into
// camera 1. K is the intrinsic matrix of the image as stored, in COLMAP's
// pixel convention (the image's top-left corner is (0, 0), as in the files
// SuperGlue made from COLMAP models); rot0/rot1 (quarter turns SuperGlue
// applies before matching) must be 0 here: features are always extracted on
// the image as stored.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pairs/pair_file.h"
#include "scene/reconstruction.h"

namespace sceneglue {

struct RelativePosePair {
  std::string name0, name1;
  Eigen::Matrix3d K0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d K1 = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d T_0to1 = Eigen::Matrix4d::Identity();  // cam1_from_cam0
};

constexpr int kRelativePosePairColumns = 38;

// Throws Error naming the file and line for a wrong column count, a number
// that does not parse, a non-zero rotation, a singular K or a non-rigid T.
std::vector<RelativePosePair> ReadRelativePosePairs(const std::string& path);

// Writes atomically, full double precision.
void WriteRelativePosePairs(const std::string& path, const std::vector<RelativePosePair>& pairs);

// The pinhole K of a camera (COLMAP convention). Cameras with non-zero
// distortion cannot be written as a plain K: Error naming `what`.
Eigen::Matrix3d PinholeMatrix(const Camera& camera, const std::string& what);

// GT pairs for `pairs` (all image pairs of the model in name order when
// empty) from a model with known cameras. Throws Error naming a pair whose
// image is not in the model.
std::vector<RelativePosePair> MakeRelativePosePairs(const Reconstruction& model, const std::vector<ImagePair>& pairs);

}  // namespace sceneglue
