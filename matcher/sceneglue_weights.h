// Loading and saving whole SceneGlue / SuperPoint-MS weight files: the config
// travels as JSON in `__metadata__["config"]`.
#pragma once

#include <map>
#include <string>

#include "matcher/model_config.h"
#include "matcher/sceneglue_model.h"
#include "matcher/superpoint_ms.h"
#include "storage/safetensors.h"

namespace sceneglue {

// Reads the config from the file's metadata, builds the model, loads the
// weights strictly and switches to eval mode.
SceneGlueModel LoadSceneGlueModel(const std::string& path);
SceneGlueModel LoadSceneGlueModel(const SafetensorsFile& file);
SceneGlueConfig ReadSceneGlueConfig(const SafetensorsFile& file);

SuperPointMS LoadSuperPointModel(const std::string& path);

// Writes the model's weights with its config (and `extra_metadata`) atomically.
void SaveSceneGlueModel(const SceneGlueModel& model, const std::string& path, DType float_dtype,
                        const std::map<std::string, std::string>& extra_metadata = {});

}  // namespace sceneglue
