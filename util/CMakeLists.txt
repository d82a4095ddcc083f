sg_add_library(NAME sceneglue_util SOURCES file_utils.cc cpu_features.cc progress.cc)
