# Keypoint refinement after matching: tracks from matches (union-find) and
# track-level patch alignment with Ceres (torch-free).
find_package(Ceres REQUIRED)
sg_add_library(NAME sceneglue_refine
  SOURCES track_graph.cc observation_window.cc keypoint_refiner.cc
  DEPS sceneglue_features sceneglue_util Ceres::ceres ${OpenCV_LIBS})
