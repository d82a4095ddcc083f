# Torch-free pieces: safetensors I/O and configs.
sg_add_library(NAME sceneglue_weights_io
  SOURCES safetensors.cc model_config.cc default_weights.cc weights_file_edit.cc
  DEPS sceneglue_util nlohmann_json::nlohmann_json)
include(GNUInstallDirs)
target_compile_definitions(sceneglue_weights_io PRIVATE
  SCENEGLUE_INSTALL_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/sceneglue/models"
  SCENEGLUE_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

# matches.h5 reading and writing (torch-free).
sg_add_library(NAME sceneglue_match_io SOURCES match_file.cc DEPS sceneglue_features sceneglue_storage)

if(SCENEGLUE_FUZZ)
  return()  # the fuzz build has no libtorch
endif()

# The network (every torch translation unit of the project lives here).
sg_add_library(NAME sceneglue_network
  SOURCES torch_utils.cc wave_position_encoder.cc attention_block.cc parallel_attention_block.cc
          serial_attention_block.cc keypoint_mlp_encoder.cc
          visibility_transformer.cc optimal_transport.cc sceneglue_model.cc baseline_init.cc
          superpoint_ms.cc state_dict_io.cc sceneglue_weights.cc precision.cc
          benchmark_runners.cc
  DEPS sceneglue_weights_io sceneglue_util ${TORCH_LIBRARIES})
# <torch/torch.h> costs ~25 s per translation unit: precompile it once.
target_precompile_headers(sceneglue_network PRIVATE <torch/torch.h>)

# Torch-free nearest-neighbour matcher.
sg_add_library(NAME sceneglue_nn_matcher SOURCES nn_matcher.cc DEPS sceneglue_features ${OpenCV_LIBS})

# The SceneGlue pair matcher behind a torch-free header.
sg_add_library(NAME sceneglue_matcher
  SOURCES sceneglue_matcher.cc superpoint_extractor.cc
  DEPS sceneglue_features
  PRIVATE_DEPS sceneglue_network)
target_precompile_headers(sceneglue_matcher REUSE_FROM sceneglue_network)

# The trainer: network + data generation; its header is torch-free.
sg_add_library(NAME sceneglue_trainer
  SOURCES trainer.cc training_loss.cc pair_cache.cc
  DEPS sceneglue_training_data
  PRIVATE_DEPS sceneglue_network)
target_precompile_headers(sceneglue_trainer REUSE_FROM sceneglue_network)
