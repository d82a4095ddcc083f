# Synthetic data with exact ground truth: homographies, rendered scenes,
# synthetic SfM datasets.
sg_add_library(NAME sceneglue_synthetic
  SOURCES textured_scene.cc random_homography.cc rendered_scene.cc synthetic_dataset.cc
  DEPS sceneglue_util sceneglue_geometry sceneglue_scene ${OpenCV_LIBS})
