# The matcher: the SceneGlue network (every torch translation unit of the
# inference side lives here, behind torch-free headers such as
# sceneglue_matcher.h), its weights and configs, SuperPoint extraction, the
# nearest-neighbour matcher and the benchmark runners.
set(SG_MATCHER_TORCH_FREE_SOURCES model_config.cc inference_engine.cc default_weights.cc weights_file_edit.cc nn_matcher.cc)
set(SG_MATCHER_TORCH_SOURCES
  torch_utils.cc folded_pointwise_chain.cc wave_position_encoder.cc attention_block.cc parallel_attention_block.cc serial_attention_block.cc
  keypoint_mlp_encoder.cc visibility_transformer.cc visibility_pruning.cc candidate_keypoints.cc optimal_transport.cc assignment_maxima.cc fused_sinkhorn.cc dual_softmax_maxima.cc fused_attention.cc bf16_dot_kernels.cc attention_softmax.cc attention_layout.cc channel_layer_norm.cc float32_gemm.cc sceneglue_model.cc baseline_init.cc
  superpoint_ms.cc state_dict_io.cc sceneglue_weights.cc precision.cc benchmark_runners.cc
  sceneglue_matcher.cc superpoint_extractor.cc)
if(SCENEGLUE_FUZZ)
  # The fuzz build has no libtorch: the folder's torch-free sources only.
  sg_add_library(NAME sceneglue_matcher SOURCES ${SG_MATCHER_TORCH_FREE_SOURCES}
    DEPS sceneglue_features sceneglue_storage sceneglue_util nlohmann_json::nlohmann_json ${OpenCV_LIBS})
else()
  sg_add_library(NAME sceneglue_matcher SOURCES ${SG_MATCHER_TORCH_FREE_SOURCES} ${SG_MATCHER_TORCH_SOURCES}
    DEPS sceneglue_features sceneglue_storage sceneglue_util nlohmann_json::nlohmann_json ${OpenCV_LIBS}
    PRIVATE_DEPS ${TORCH_LIBRARIES})
  target_include_directories(sceneglue_matcher PRIVATE ${SCENEGLUE_DNNL_INCLUDE_DIR})
  target_link_libraries(sceneglue_matcher PRIVATE ${SCENEGLUE_DNNL_LIBRARY})
  # <torch/torch.h> costs ~25 s per translation unit: precompile it once.
  target_precompile_headers(sceneglue_matcher PRIVATE <torch/torch.h>)
endif()
# On the one source that needs them: a target-wide definition would be baked
# into the precompiled header, which training/ and the tests reuse without it.
include(GNUInstallDirs)
set_source_files_properties(default_weights.cc PROPERTIES COMPILE_DEFINITIONS
  "SCENEGLUE_INSTALL_MODELS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/sceneglue/models\";SCENEGLUE_SOURCE_MODELS_DIR=\"${PROJECT_SOURCE_DIR}/models\"")
# The fused Sinkhorn's and the attention softmax's loops run on libtorch's OpenMP pool and vectorise with `omp simd`.
if(NOT SCENEGLUE_FUZZ)
  find_package(OpenMP REQUIRED)
  # -fopenmp on this source only: on the whole target it would change the
  # precompiled header that training/ and the tests reuse.
  target_link_libraries(sceneglue_matcher PRIVATE ${OpenMP_CXX_LIBRARIES})
  set_source_files_properties(fused_sinkhorn.cc float32_gemm.cc bf16_dot_kernels.cc dual_softmax_maxima.cc assignment_maxima.cc attention_softmax.cc attention_layout.cc channel_layer_norm.cc PROPERTIES SKIP_PRECOMPILE_HEADERS ON
                              COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
endif()
