#include "matcher/weights_file_edit.h"

#include <utility>
#include <vector>

#include "matcher/model_config.h"
#include "storage/safetensors.h"
#include "util/error.h"

namespace sceneglue {

void SetMatchThreshold(const std::string& input, const std::string& output, double threshold) {
  const SafetensorsFile file = SafetensorsFile::Read(input);
  SG_CHECK(file.Metadata().count("config") > 0, input, ": no __metadata__[\"config\"]; not a SceneGlue weights file");
  SceneGlueConfig config = SceneGlueConfig::FromJson(file.MetadataValue("config"), input);
  config.match_threshold = threshold;
  try {
    config.Check();
  } catch (const Error& e) {
    SG_THROW(input, ": ", e.what());
  }
  std::map<std::string, std::string> metadata = file.Metadata();
  metadata["config"] = config.ToJson();
  std::vector<std::pair<std::string, SafeTensor>> tensors;
  for (const std::string& name : file.Names()) tensors.emplace_back(name, file.Get(name));
  WriteSafetensors(output, tensors, metadata);
}

}  // namespace sceneglue
