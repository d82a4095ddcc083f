// SceneGlue as a pair matcher over ImageFeatures: a torch-free interface (the
// network stays behind a pimpl, so callers never include torch headers).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "features/image_features.h"
#include "matcher/visibility_pruning.h"

namespace sceneglue {

struct SceneGlueMatcherOptions {
  std::string weights_path;        // a SceneGlue safetensors file (config in its metadata)
  std::string precision = "auto";  // auto | fp32 | bf16
  double match_threshold = -1.0;   // < 0: the weights' config value
  int sinkhorn_iterations = -1;    // < 0: the weights' config value
  int num_threads = 0;             // 0: automatic (util/thread_count.h: OMP_NUM_THREADS, Slurm, affinity)
  // fast: the fused Sinkhorn kernel (matcher/fused_sinkhorn.h) and tiled
  // attention (InferenceEngine::kFast); reference: libtorch ops throughout.
  std::string engine = "fast";
  // > 0: visibility-guided pruning at this intermediate visibility
  // (matcher/visibility_pruning.h); 0: off.
  double prune_visibility = 0.0;
  std::string prune_signal = "assignment";  // PruningSignalNames(): what prune_visibility thresholds

  void Check() const;
  VisibilityPruningOptions Pruning() const;  // the two above as the model's options, checked
};

class SceneGlueMatcher {
 public:
  explicit SceneGlueMatcher(const SceneGlueMatcherOptions& options);
  ~SceneGlueMatcher();
  SceneGlueMatcher(SceneGlueMatcher&&) noexcept;

  // Matches image 0 to image 1; fills visibility0/1. The descriptor dimension
  // must equal the weights' descriptor_dim (an Error names both numbers).
  // Safe to call from several threads at once; each call runs on NumThreads().
  PairMatches Match(const ImageFeatures& features0, const ImageFeatures& features1) const;

  int DescriptorDim() const;
  std::string ResolvedPrecision() const;
  // The intra-op thread count in use and where it came from (for logs).
  int NumThreads() const;
  std::string ThreadSource() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What `sceneglue model-info` prints: config and parameter counts per module.
struct ModelSummary {
  std::string kind;  // "sceneglue" or "superpoint_ms"
  std::string config_json;
  std::vector<std::pair<std::string, int64_t>> parameters_per_module;
  int64_t total_parameters = 0;
  int64_t buffer_elements = 0;
  std::map<std::string, std::string> metadata;
};

// Loads the file strictly into the matching network (so a summary proves the
// file fits the architecture) and counts its parameters.
ModelSummary SummarizeModelFile(const std::string& path);

}  // namespace sceneglue
