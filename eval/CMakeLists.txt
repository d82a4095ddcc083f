sg_add_library(NAME sceneglue_eval
  SOURCES homography_ground_truth.cc homography_dataset.cc pose_auc.cc
  DEPS sceneglue_features sceneglue_synthetic ${OpenCV_LIBS})
sg_add_library(NAME sceneglue_model_eval SOURCES model_alignment.cc strecha_cameras.cc DEPS sceneglue_colmap sceneglue_geometry)
sg_add_library(NAME sceneglue_relpose_eval SOURCES relpose_pairs.cc relative_pose_eval.cc
  DEPS sceneglue_colmap sceneglue_eval sceneglue_pairs sceneglue_features ${OpenCV_LIBS})
