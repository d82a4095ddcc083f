sg_add_library(NAME sceneglue_colmap
  SOURCES camera_models.cc database_layout.cc database.cc database_matches.cc database_frames.cc reconstruction.cc model_io.cc model_io_rigs.cc colmap_runner.cc intrinsics_list.cc
    nvm_reader.cc
  DEPS sceneglue_util sceneglue_geometry SQLite::SQLite3 Eigen3::Eigen)
sg_add_library(NAME sceneglue_colmap_import
  SOURCES database_import.cc geometric_verification.cc colmap_features.cc
  DEPS sceneglue_colmap sceneglue_features sceneglue_match_io sceneglue_pairs ${OpenCV_LIBS})
