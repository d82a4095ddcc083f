add_executable(sceneglue main.cc model_info_command.cc demo_command.cc extract_command.cc match_command.cc
  viz_command.cc eval_command.cc train_command.cc sfm_pipeline.cc sfm_command.cc sfm_demo_command.cc
  triangulate_command.cc eval_model_command.cc colmap_match_command.cc batch_command.cc
  localize_command.cc localize_inloc_command.cc convert_command.cc eval_relpose_command.cc merge_command.cc bench_command.cc)
target_link_libraries(sceneglue PRIVATE
  sceneglue_matcher sceneglue_nn_matcher sceneglue_match_io sceneglue_features sceneglue_synthetic sceneglue_eval
  sceneglue_pairs sceneglue_pair_generation sceneglue_storage sceneglue_trainer sceneglue_training_data
  sceneglue_colmap sceneglue_colmap_import sceneglue_model_eval sceneglue_relpose_eval sceneglue_synthetic_dataset sceneglue_localization
  CLI11::CLI11)
target_compile_options(sceneglue PRIVATE ${SG_WARNING_FLAGS})
install(TARGETS sceneglue RUNTIME DESTINATION bin)
sg_use_fast_allocator(sceneglue)
