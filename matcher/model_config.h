// SceneGlue matcher configuration, with the official config key names.
//
// The config travels in a weights file's `__metadata__["config"]` as JSON. Only
// the first stage of `depths` / `num_heads` / `embed_dim` is used by the
// official model (see the fixture README, section 7); the remaining keys are
// accepted so official configs parse, and validated where they could mislead.
#pragma once

#include <string>
#include <vector>

namespace sceneglue {

struct SceneGlueConfig {
  int descriptor_dim = 256;
  std::vector<int> embed_dim = {256, 256};
  std::vector<int> depths = {9};
  std::vector<int> num_heads = {4};
  int x_ratio = 4;    // Wave-PE amplitude MLP hidden width = x_ratio * C
  int m_ratio = 4;    // Wave-PE merge MLP hidden width = m_ratio * C
  int mlp_ratio = 2;  // attention-block MLP hidden width = mlp_ratio * C
  int sinkhorn_iterations = 40;
  double match_threshold = 0.2;
  std::vector<int> num_group_tokens = {2, 0};
  std::vector<int> num_output_groups = {2};
  double attention_dropout = 0.0;
  bool hard_assignment = true;
  bool hard_score = false;
  std::vector<int> keypoint_encoder = {32, 64, 128, 256};

  // SceneGlue-C++ extensions (absent from official configs, whose defaults
  // they keep). They exist for the paper's ablations and for SIFT at C != 128.
  std::string attention = "parallel";     // parallel (official) | serial (SuperGlue-style self, then cross)
  std::string position_encoder = "wave";  // wave (official Wave-PE) | mlp (SuperGlue keypoint MLP `kenc`)
  bool visibility_decoder = true;         // false: no `gnn.grouping`, visibility outputs are 0

  // Model width C = embed_dim[0]. The official configs set it to
  // descriptor_dim; when it differs, a 1x1 `input_proj` maps descriptors to C.
  int Width() const { return embed_dim.at(0); }
  bool HasInputProjection() const { return Width() != descriptor_dim; }
  int NumLayers() const { return depths.at(0); }
  int NumHeads() const { return num_heads.at(0); }
  int NumSceneTokens() const { return num_group_tokens.at(0); }

  // Throws Error with a message naming the offending key.
  void Check() const;

  // Same modules and parameter shapes (weights of one load into the other);
  // inference settings (match_threshold, sinkhorn_iterations, ...) may differ.
  bool SameArchitecture(const SceneGlueConfig& other) const;

  // Parses JSON with the official keys; unknown keys and wrong types are errors.
  // Keys that are absent keep their defaults. `source` names the input in errors.
  static SceneGlueConfig FromJson(const std::string& json_text, const std::string& source);
  std::string ToJson() const;
};

}  // namespace sceneglue
