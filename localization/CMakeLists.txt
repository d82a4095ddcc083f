find_package(Ceres REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
sg_add_library(NAME sceneglue_absolute_pose SOURCES p3p.cc absolute_pose.cc
  DEPS sceneglue_colmap sceneglue_geometry Ceres::ceres)
sg_add_library(NAME sceneglue_localization SOURCES query_localizer.cc localization_eval.cc inloc_dataset.cc
  DEPS sceneglue_absolute_pose sceneglue_colmap sceneglue_features PRIVATE_DEPS PkgConfig::MATIO)
