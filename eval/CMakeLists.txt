# Evaluation: homography ground truth and datasets, relative pose, pose AUC,
# model alignment.
sg_add_library(NAME sceneglue_eval
  SOURCES homography_ground_truth.cc homography_dataset.cc pose_auc.cc model_alignment.cc relpose_pairs.cc
          relative_pose_eval.cc pose_strata.cc
  DEPS sceneglue_features sceneglue_synthetic sceneglue_scene sceneglue_geometry sceneglue_pairs ${OpenCV_LIBS})
