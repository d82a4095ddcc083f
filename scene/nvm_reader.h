// VisualSfM NVM_V3 models (Aachen v1.0 ships its reference as
// aachen_cvpr2018_db.nvm) converted to a COLMAP model, with the intrinsics
// taken from an HLoc intrinsics list (the NVM keeps only one focal length).
//
// Camera line: `name focal qw qx qy qz cx cy cz radial 0`, (qw..qz) the
// world-to-camera rotation and (cx, cy, cz) the camera centre. Point line:
// `X Y Z R G B n (image feature x y)*n`, x y relative to the image centre.
#pragma once

#include <map>
#include <string>

#include "scene/reconstruction.h"

namespace sceneglue {

// Throws Error naming the file and line; every NVM image must have intrinsics.
Reconstruction ReadNvmModel(const std::string& nvm_path, const std::map<std::string, Camera>& intrinsics);

}  // namespace sceneglue
