# HDF5 files (sharded, crash-safe writers; worker segments; item manifests)
# and safetensors files.
find_package(HDF5 REQUIRED COMPONENTS C)
sg_add_library(NAME sceneglue_storage
  SOURCES h5_file.cc sharded_h5_writer.cc worker_output.cc item_manifest.cc safetensors.cc
  DEPS sceneglue_util nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES})
target_include_directories(sceneglue_storage PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(sceneglue_storage PUBLIC ${HDF5_C_DEFINITIONS})
