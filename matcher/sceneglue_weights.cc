#include "matcher/sceneglue_weights.h"

#include "matcher/state_dict_io.h"
#include "util/error.h"

namespace sceneglue {

SceneGlueConfig ReadSceneGlueConfig(const SafetensorsFile& file) {
  SG_CHECK(file.Metadata().count("config") > 0, file.Source(),
           ": no __metadata__[\"config\"]; SceneGlue weight files carry their model config");
  return SceneGlueConfig::FromJson(file.MetadataValue("config"), file.Source());
}

SceneGlueModel LoadSceneGlueModel(const SafetensorsFile& file) {
  SceneGlueModel model(ReadSceneGlueConfig(file));
  LoadStateDictStrict(*model, file);
  model->eval();
  return model;
}

SceneGlueModel LoadSceneGlueModel(const std::string& path) { return LoadSceneGlueModel(SafetensorsFile::Read(path)); }

SuperPointMS LoadSuperPointModel(const std::string& path) {
  const SafetensorsFile file = SafetensorsFile::Read(path);
  SuperPointConfig config;
  if (file.Metadata().count("config") > 0) {
    config = SuperPointConfig::FromJson(file.MetadataValue("config"), path);
  }
  SuperPointMS model(config);
  LoadStateDictStrict(*model, file);
  model->eval();
  return model;
}

void SaveSceneGlueModel(const SceneGlueModel& model, const std::string& path, DType float_dtype,
                        const std::map<std::string, std::string>& extra_metadata) {
  std::map<std::string, std::string> metadata = extra_metadata;
  metadata["config"] = model->Config().ToJson();
  if (metadata.count("format") == 0) metadata["format"] = "SceneGlue-C++ weights (official state_dict key names)";
  WriteSafetensors(path, StateDictToSafeTensors(*model, float_dtype), metadata);
}

}  // namespace sceneglue
