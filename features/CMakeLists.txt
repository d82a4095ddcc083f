sg_add_library(NAME sceneglue_features
  SOURCES image_features.cc sift_extractor.cc
  DEPS sceneglue_util ${OpenCV_LIBS})
