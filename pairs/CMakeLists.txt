sg_add_library(NAME sceneglue_pairs SOURCES pair_file.cc DEPS sceneglue_util)
