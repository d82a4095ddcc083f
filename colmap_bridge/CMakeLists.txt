# The bridge to COLMAP: its SQLite database (every layout), importing our
# features and matches, geometric verification, running the colmap binary.
sg_add_library(NAME sceneglue_colmap_bridge
  SOURCES database_layout.cc database.cc database_matches.cc database_frames.cc database_keypoint_backup.cc colmap_runner.cc
          database_import.cc geometric_verification.cc colmap_features.cc
  DEPS sceneglue_util sceneglue_scene sceneglue_features sceneglue_pairs SQLite::SQLite3 Eigen3::Eigen ${OpenCV_LIBS})
