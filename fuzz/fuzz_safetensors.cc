// The safetensors parser and the model config inside it (weights files are
// downloaded from the internet: the most exposed reader we have).
#include <vector>

#include "fuzz/fuzz_input.h"
#include "matcher/model_config.h"
#include "storage/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sceneglue;
  fuzz::ExpectOnlyErrors([&] {
    const SafetensorsFile file = SafetensorsFile::Parse(std::vector<uint8_t>(data, data + size), "fuzz.safetensors");
    size_t checksum = 0;
    for (const std::string& name : file.Names()) {
      const SafeTensor& tensor = file.Get(name);
      // The parser promises data.size() == numel * dtype size: touch every byte.
      if (tensor.data.size() != static_cast<size_t>(tensor.NumElements()) * DTypeSize(tensor.dtype)) __builtin_trap();
      for (uint8_t b : tensor.data) checksum += b;
    }
    if (file.Metadata().count("config")) {
      SceneGlueConfig::FromJson(file.MetadataValue("config"), "fuzz.safetensors").Check();
    }
    (void)checksum;
  });
  return 0;
}
