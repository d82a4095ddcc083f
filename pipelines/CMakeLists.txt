# The pipeline steps, one file each (HLoc's shape): Run<Step>(options) for
# every `sceneglue` command, callable in-process by tests and other programs.
sg_add_library(NAME sceneglue_pipelines
  SOURCES extract.cc match.cc pair_group_matching.cc pairs.cc import.cc sfm.cc batch.cc triangulate.cc colmap_match.cc localize.cc
          localize_inloc.cc demo.cc demo_matching.cc eval_homography.cc eval_relpose.cc eval_model.cc merge.cc
          bench_matcher.cc bench_refine.cc viz.cc test_hooks.cc option_vocabulary.cc option_tables_steps.cc option_tables_colmap.cc option_tables_localize.cc verify.cc reconstruct.cc convert.cc train_pairs.cc refine.cc colmap_refine.cc query_refinement.cc report.cc
  DEPS sceneglue_training sceneglue_report sceneglue_refine sceneglue_matcher sceneglue_eval sceneglue_localization sceneglue_colmap_bridge
       sceneglue_pairs sceneglue_synthetic sceneglue_features sceneglue_storage sceneglue_scene sceneglue_util
       nlohmann_json::nlohmann_json ${OpenCV_LIBS})
