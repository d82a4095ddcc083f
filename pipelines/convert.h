// `sceneglue convert nvm|strecha` as functions: reference models from other
// formats into COLMAP model files.
#pragma once

#include <string>

#include "scene/reconstruction.h"

namespace sceneglue {

struct ConvertOptions {
  std::string input;       // NVM file, or folder of Strecha .camera files
  std::string intrinsics;  // nvm: intrinsics list of its images
  std::string out;         // model folder
  std::string format = "bin";  // bin | txt

  void Check() const;
};

ModelStatistics RunConvertNvm(const ConvertOptions& options);
ModelStatistics RunConvertStrecha(const ConvertOptions& options);

}  // namespace sceneglue
