// `sceneglue convert nvm|strecha|nerf` as functions: reference models from other
// formats into COLMAP model files.
#pragma once

#include <string>

#include "scene/reconstruction.h"

namespace sceneglue {

struct ConvertOptions {
  std::string input;           // NVM file, folder of Strecha .camera files, or transforms.json
  std::string image_root;      // nerf: the folder image names are relative to (empty: the file's)
  std::string intrinsics;      // nvm: intrinsics list of its images
  std::string out;             // model folder
  std::string format = "bin";  // bin | txt

  void Check() const;
};

ModelStatistics RunConvertNvm(const ConvertOptions& options);
ModelStatistics RunConvertStrecha(const ConvertOptions& options);
ModelStatistics RunConvertNerf(const ConvertOptions& options);

}  // namespace sceneglue
