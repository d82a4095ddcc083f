find_package(HDF5 REQUIRED COMPONENTS C)
sg_add_library(NAME sceneglue_storage
  SOURCES h5_file.cc sharded_h5_writer.cc worker_output.cc item_manifest.cc
  DEPS sceneglue_util ${HDF5_C_LIBRARIES})
target_include_directories(sceneglue_storage PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(sceneglue_storage PUBLIC ${HDF5_C_DEFINITIONS})
