# Training: homography and rendered 3D training pairs, the pair cache, the
# loss and the trainer (torch inside; trainer.h is torch-free).
sg_add_library(NAME sceneglue_training
  SOURCES training_pairs.cc rendered_training_pairs.cc pair_cache.cc training_loss.cc trainer.cc
          real_pair_labels.cc real_label_quality.cc real_pair_cache.cc parameter_average.cc keypoint_attachment.cc
          real_pair_sampling.cc
  DEPS sceneglue_features sceneglue_eval sceneglue_synthetic sceneglue_matcher ${OpenCV_LIBS}
  PRIVATE_DEPS ${TORCH_LIBRARIES})
sg_reuse_torch_pch(sceneglue_training)
