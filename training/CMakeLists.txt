sg_add_library(NAME sceneglue_training_data
  SOURCES training_pairs.cc rendered_training_pairs.cc
  DEPS sceneglue_features sceneglue_eval sceneglue_synthetic ${OpenCV_LIBS})
