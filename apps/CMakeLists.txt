add_executable(sceneglue main.cc model_info_command.cc demo_command.cc)
target_link_libraries(sceneglue PRIVATE
  sceneglue_matcher sceneglue_nn_matcher sceneglue_features sceneglue_synthetic sceneglue_eval
  CLI11::CLI11)
target_compile_options(sceneglue PRIVATE ${SG_WARNING_FLAGS})
install(TARGETS sceneglue RUNTIME DESTINATION bin)
sg_use_fast_allocator(sceneglue)
