sg_add_library(NAME sceneglue_eval
  SOURCES homography_ground_truth.cc
  DEPS sceneglue_features ${OpenCV_LIBS})
