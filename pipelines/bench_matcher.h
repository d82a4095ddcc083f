// `sceneglue bench matcher` as a function.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <cstdint>
#include "matcher/inference_engine.h"
#include "matcher/visibility_pruning.h"
#include "util/error.h"

namespace sceneglue {

struct BenchMatcherOptions {
  std::string weights;
  int keypoints = 2048;
  std::string precision = "auto";
  std::string engine = "fast";    // SceneGlueMatcherOptions::engine
  double prune_visibility = 0.0;  // SceneGlueMatcherOptions::prune_visibility
  std::string prune_signal = "assignment";
  int threads = 0;
  int repeats = 5;
  int gemm_size = 2048;

  void Check() const {
    SG_CHECK(keypoints > 0 && repeats > 0 && gemm_size >= 0, "bench matcher: --keypoints and --repeats must be > 0");
    ParseInferenceEngine(engine, "bench matcher: --engine");
    CheckedPruningOptions(prune_visibility, prune_signal, "bench matcher: --prune-signal");
  }
};

void RunBenchMatcher(const BenchMatcherOptions& o);

}  // namespace sceneglue
