sg_add_library(NAME sceneglue_synthetic
  SOURCES textured_scene.cc random_homography.cc
  DEPS sceneglue_util ${OpenCV_LIBS})
