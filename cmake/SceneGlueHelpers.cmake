# Small helpers so every pipeline stage is declared the same way.
#
#   sg_add_library(NAME name SOURCES a.cc b.cc DEPS lib1 lib2 [PRIVATE_DEPS ...])
#   sg_add_test(NAME name SOURCES t.cc DEPS lib1 ...)
#   sg_add_benchmark(NAME name SOURCES b.cc DEPS lib1 ...)
#   (tests and benchmarks load OpenBLAS first, as the executables: sg_prefer_openblas)

function(sg_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${ARG_NAME} PRIVATE ${SG_WARNING_FLAGS})
endfunction()

# RESOURCE_LOCK name: the test binary's cases never run at the same time as
# other tests holding the same lock (two trainers with two OpenMP threads
# each on two cores slow each other down ~30x).
# LABEL: the CTest label of every case (default "unit": in-process and fast,
# `ctest -L unit`); "e2e" for suites that run the CLI or COLMAP end to end,
# "training" for the trainer's (minutes of CPU training).
function(sg_add_test)
  cmake_parse_arguments(ARG "" "NAME;RESOURCE_LOCK;LABEL" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_options(${ARG_NAME} PRIVATE ${SG_WARNING_FLAGS})
  sg_prefer_openblas(${ARG_NAME})  # the numerics the shipped binary has
  # Tests find ../shared relative to the source tree unless SCENEGLUE_SHARED is set.
  target_compile_definitions(${ARG_NAME} PRIVATE
    SCENEGLUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(properties ENVIRONMENT "OMP_NUM_THREADS=2" LABELS ${ARG_LABEL})
  if(ARG_RESOURCE_LOCK)
    list(APPEND properties RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 120 PROPERTIES ${properties})
endfunction()

function(sg_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_compile_options(${ARG_NAME} PRIVATE ${SG_WARNING_FLAGS})
  sg_prefer_openblas(${ARG_NAME})
endfunction()

# Makes jemalloc the allocator of an executable, configured never to return
# freed pages to the OS (util/jemalloc_config.cc explains why).
function(sg_use_fast_allocator target)
  if(SCENEGLUE_JEMALLOC_LIBRARY)
    target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/util/jemalloc_config.cc)
    target_link_libraries(${target} PRIVATE ${SCENEGLUE_JEMALLOC_LIBRARY})
  endif()
endfunction()

# sg_prefer_openblas(target): OpenBLAS among the binary's first libraries (kept
# though the binary calls none of it directly), so that every BLAS symbol of
# every library (libtorch's sgemm_ included) binds to it, not to the ATLAS
# that Debian's Ceres targets link (docs/BENCHMARKS.md, "float32 GEMMs").
function(sg_prefer_openblas target)
  if(SCENEGLUE_OPENBLAS_LIBRARY)
    target_link_libraries(${target} PRIVATE "-Wl,--push-state,--no-as-needed" ${SCENEGLUE_OPENBLAS_LIBRARY}
                          "-Wl,--pop-state")
  endif()
endfunction()

# sg_embed_text(OUT_VAR SYMBOL file): a generated .cc defining
# `extern const char SYMBOL[]` with the file's text, regenerated when it changes.
function(sg_embed_text out_var symbol file)
  get_filename_component(name ${file} NAME)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded_${name}.cc)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${file} -DOUTPUT=${output} -DSYMBOL=${symbol}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${file} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding ${name}")
  set(${out_var} ${output} PARENT_SCOPE)
endfunction()

# Reuses sceneglue_matcher's precompiled <torch/torch.h> in `target`. The PCH
# is compiled as library code (-fPIC); GCC ignores a PCH built with other
# position-independence flags (-Winvalid-pch), and executables get -fPIE, so
# their translation units are compiled with -fPIC as well (harmless in a PIE).
function(sg_reuse_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM sceneglue_matcher)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_compile_options(${target} PRIVATE -fPIC)
  endif()
endfunction()
