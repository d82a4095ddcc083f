# Query localization: P3P / PnP + RANSAC, the HLoc-style localizer, InLoc
# data and the localization evaluation.
find_package(Ceres REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
sg_add_library(NAME sceneglue_localization
  SOURCES p3p.cc absolute_pose.cc query_localizer.cc localization_eval.cc inloc_dataset.cc
  DEPS sceneglue_scene sceneglue_geometry sceneglue_features Ceres::ceres PRIVATE_DEPS PkgConfig::MATIO)
