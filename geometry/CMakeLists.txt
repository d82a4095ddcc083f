sg_add_library(NAME sceneglue_geometry SOURCES rigid3d.cc DEPS sceneglue_util Eigen3::Eigen)
