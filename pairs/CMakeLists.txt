# Pair lists: HLoc pair files, exhaustive / sequential / covisibility / pose
# pairs, VLAD retrieval.
sg_add_library(NAME sceneglue_pairs SOURCES pair_file.cc pair_generation.cc vlad_retrieval.cc
  DEPS sceneglue_util sceneglue_scene sceneglue_features ${OpenCV_LIBS})
