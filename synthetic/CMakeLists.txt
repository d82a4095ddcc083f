sg_add_library(NAME sceneglue_synthetic
  SOURCES textured_scene.cc random_homography.cc rendered_scene.cc
  DEPS sceneglue_util sceneglue_geometry ${OpenCV_LIBS})
sg_add_library(NAME sceneglue_synthetic_dataset SOURCES synthetic_dataset.cc
  DEPS sceneglue_synthetic sceneglue_colmap ${OpenCV_LIBS})
