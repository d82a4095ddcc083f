# The `sceneglue` executable: one file per command (flags -> options -> a
# pipelines/ call).
add_executable(sceneglue main.cc
  extract_command.cc match_command.cc pairs_command.cc import_command.cc sfm_command.cc batch_command.cc
  triangulate_command.cc colmap_match_command.cc localize_command.cc localize_inloc_command.cc demo_command.cc
  demo_matching_command.cc eval_command.cc option_registrars.cc matcher_option_registrars.cc eval_relpose_command.cc eval_model_command.cc merge_command.cc
  bench_command.cc viz_command.cc train_command.cc train_pairs_command.cc refine_command.cc report_command.cc convert_command.cc model_info_command.cc
  cli_suggestions.cc)
target_link_libraries(sceneglue PRIVATE sceneglue_pipelines CLI11::CLI11)
target_compile_options(sceneglue PRIVATE ${SG_WARNING_FLAGS})
install(TARGETS sceneglue RUNTIME DESTINATION bin)
sg_use_fast_allocator(sceneglue)
sg_prefer_openblas(sceneglue)
