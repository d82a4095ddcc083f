# libFuzzer targets (SCENEGLUE_FUZZ=ON with clang: scripts/fuzz.sh) and, in
# the normal build, the same targets as corpus-replay programs run by CTest
# (a smoke run of every committed corpus input and of mutations of them).
set(SG_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(sg_add_fuzzer NAME)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(SCENEGLUE_FUZZ)
    add_executable(${NAME} ${NAME}.cc)
    target_link_libraries(${NAME} PRIVATE ${ARG_DEPS})
    target_link_options(${NAME} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${NAME}_replay ${NAME}.cc replay_main.cc)
    target_link_libraries(${NAME}_replay PRIVATE ${ARG_DEPS})
    target_compile_options(${NAME}_replay PRIVATE ${SG_WARNING_FLAGS})
    add_test(NAME FuzzSmoke.${NAME} COMMAND ${NAME}_replay --mutations 3000 ${SG_FUZZ_CORPUS}/${NAME})
    set_tests_properties(FuzzSmoke.${NAME} PROPERTIES LABELS "unit;fuzz")
  endif()
endfunction()

sg_add_fuzzer(fuzz_safetensors DEPS sceneglue_storage sceneglue_matcher)
sg_add_fuzzer(fuzz_text_lists DEPS sceneglue_pairs sceneglue_colmap_bridge sceneglue_features)
sg_add_fuzzer(fuzz_colmap_model DEPS sceneglue_colmap_bridge)
sg_add_fuzzer(fuzz_feature_matches_h5 DEPS sceneglue_features sceneglue_features sceneglue_storage)
sg_add_fuzzer(fuzz_colmap_database DEPS sceneglue_colmap_bridge)

add_executable(write_seed_databases write_seed_databases.cc)
target_link_libraries(write_seed_databases PRIVATE sceneglue_colmap_bridge SQLite::SQLite3)
