find_package(Ceres REQUIRED)
sg_add_library(NAME sceneglue_absolute_pose SOURCES p3p.cc absolute_pose.cc
  DEPS sceneglue_colmap sceneglue_geometry Ceres::ceres)
sg_add_library(NAME sceneglue_localization SOURCES query_localizer.cc localization_eval.cc
  DEPS sceneglue_absolute_pose sceneglue_colmap sceneglue_features)
