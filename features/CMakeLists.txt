# Local features and their files: images, SIFT, features.h5 and matches.h5
# (torch-free; SuperPoint lives with the network in matcher/).
sg_add_library(NAME sceneglue_features
  SOURCES image_features.cc image_header.cc random_features.cc exif.cc sift_extractor.cc image_resize.cc image_list.cc
          feature_file.cc feature_cache.cc match_file.cc keypoint_budget.cc
  DEPS sceneglue_util sceneglue_storage nlohmann_json::nlohmann_json ${OpenCV_LIBS})
