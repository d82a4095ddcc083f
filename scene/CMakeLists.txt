# The scene model: cameras, reconstructions, COLMAP model files, intrinsics
# lists, NVM, Strecha and NeRF transforms.json cameras (no database, no COLMAP process).
sg_add_library(NAME sceneglue_scene
  SOURCES camera_models.cc reconstruction.cc model_io.cc model_io_rigs.cc intrinsics_list.cc nvm_reader.cc
          strecha_cameras.cc nerf_transforms.cc covisibility.cc pixel_depth_index.cc
  DEPS sceneglue_util sceneglue_geometry Eigen3::Eigen nlohmann_json::nlohmann_json)
