# Keypoint refinement after matching: tracks from matches (union-find) and
# per-observation patch alignment (Levenberg-Marquardt on a bicubic
# interpolant; torch-free, no Ceres: its interpolator is only the tests' check).
sg_add_library(NAME sceneglue_refine
  SOURCES track_graph.cc bicubic_interpolant.cc observation_window.cc keypoint_refiner.cc
  DEPS sceneglue_features sceneglue_util Eigen3::Eigen ${OpenCV_LIBS})
