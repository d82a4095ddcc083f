# Torch-free pieces: safetensors I/O and configs.
sg_add_library(NAME sceneglue_weights_io
  SOURCES safetensors.cc model_config.cc
  DEPS sceneglue_util nlohmann_json::nlohmann_json)

# The network (every torch translation unit of the project lives here).
sg_add_library(NAME sceneglue_network
  SOURCES torch_utils.cc wave_position_encoder.cc parallel_attention_block.cc
          visibility_transformer.cc optimal_transport.cc sceneglue_model.cc
          superpoint_ms.cc state_dict_io.cc sceneglue_weights.cc
  DEPS sceneglue_weights_io ${TORCH_LIBRARIES})
# <torch/torch.h> costs ~25 s per translation unit: precompile it once.
target_precompile_headers(sceneglue_network PRIVATE <torch/torch.h>)
