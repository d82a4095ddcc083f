find_package(Ceres REQUIRED)
sg_add_library(NAME sceneglue_absolute_pose SOURCES p3p.cc absolute_pose.cc
  DEPS sceneglue_colmap sceneglue_geometry Ceres::ceres)
