sg_add_library(NAME sceneglue_util SOURCES file_utils.cc cpu_features.cc progress.cc stage_runner.cc text_lines.cc process_memory.cc thread_count.cc worker_split.cc parallel_for.cc input_limits.cc command_line.cc sha256.cc option_table.cc
  DEPS nlohmann_json::nlohmann_json Threads::Threads)
