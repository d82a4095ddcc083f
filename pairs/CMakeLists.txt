sg_add_library(NAME sceneglue_pairs SOURCES pair_file.cc DEPS sceneglue_util)
sg_add_library(NAME sceneglue_pair_generation SOURCES pair_generation.cc vlad_retrieval.cc
  DEPS sceneglue_pairs sceneglue_colmap sceneglue_features ${OpenCV_LIBS})
