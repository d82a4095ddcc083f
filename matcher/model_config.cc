#include "matcher/model_config.h"

#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "util/error.h"

namespace sceneglue {
namespace {

// The official model hard-codes two scene ("group") tokens.
constexpr int kSceneTokens = 2;

template <typename T>
void Read(const nlohmann::json& value, const std::string& key, const std::string& source, T* out) {
  try {
    *out = value.get<T>();
  } catch (const nlohmann::json::exception&) {
    SG_THROW(source, ": config key '", key, "' has the wrong type (got ", value.dump(), ")");
  }
}

}  // namespace

void SceneGlueConfig::Check() const {
  // Sizes come from files: bound them so a bad config is an error, not a hang or a terabyte allocation.
  constexpr int kMaxWidth = 4096, kMaxLayers = 64, kMaxIterations = 1000, kMaxRatio = 16;
  SG_CHECK(descriptor_dim <= kMaxWidth, "config: descriptor_dim ", descriptor_dim, " exceeds the limit ", kMaxWidth);
  SG_CHECK(embed_dim.empty() || embed_dim[0] <= kMaxWidth, "config: embed_dim[0] ",
           embed_dim.empty() ? 0 : embed_dim[0], " exceeds the limit ", kMaxWidth);
  SG_CHECK(depths.empty() || depths[0] <= kMaxLayers, "config: depths[0] ", depths.empty() ? 0 : depths[0],
           " exceeds the limit ", kMaxLayers);
  SG_CHECK(sinkhorn_iterations <= kMaxIterations, "config: sinkhorn_iterations ", sinkhorn_iterations,
           " exceeds the limit ", kMaxIterations);
  SG_CHECK(x_ratio <= kMaxRatio && m_ratio <= kMaxRatio && mlp_ratio <= kMaxRatio,
           "config: x_ratio, m_ratio and mlp_ratio must be <= ", kMaxRatio);
  SG_CHECK(descriptor_dim > 0, "config: descriptor_dim must be > 0, got ", descriptor_dim);
  SG_CHECK(!embed_dim.empty() && embed_dim[0] > 0, "config: embed_dim[0] (the model width) must be > 0");
  SG_CHECK(!depths.empty() && depths[0] >= 0, "config: depths[0] must be >= 0");
  SG_CHECK(!num_heads.empty() && num_heads[0] > 0, "config: num_heads[0] must be > 0");
  SG_CHECK(Width() % num_heads[0] == 0, "config: the model width embed_dim[0] (", Width(),
           ") must be divisible by num_heads[0] (", num_heads[0], ")");
  SG_CHECK(Width() % 2 == 0, "config: the model width embed_dim[0] must be even (the Wave-PE phase ",
           "MLP has C/2 hidden channels), got ", Width());
  SG_CHECK(attention == "parallel" || attention == "serial", "config: attention must be 'parallel' or 'serial', got '",
           attention, "'");
  SG_CHECK(position_encoder == "wave" || position_encoder == "mlp",
           "config: position_encoder must be 'wave' or 'mlp', got '", position_encoder, "'");
  for (int width : keypoint_encoder) {
    SG_CHECK(width > 0, "config: keypoint_encoder widths must be > 0");
  }
  SG_CHECK(x_ratio > 0, "config: x_ratio must be > 0, got ", x_ratio);
  SG_CHECK(m_ratio > 0, "config: m_ratio must be > 0, got ", m_ratio);
  SG_CHECK(mlp_ratio > 0, "config: mlp_ratio must be > 0, got ", mlp_ratio);
  SG_CHECK(sinkhorn_iterations >= 0, "config: sinkhorn_iterations must be >= 0, got ", sinkhorn_iterations);
  SG_CHECK(match_threshold >= 0.0 && match_threshold <= 1.0, "config: match_threshold must lie in [0, 1], got ",
           match_threshold);
  SG_CHECK(!num_group_tokens.empty() && num_group_tokens[0] == kSceneTokens, "config: num_group_tokens[0] must be ",
           kSceneTokens, " (the official model hard-codes two scene tokens)");
  SG_CHECK(attention_dropout >= 0.0 && attention_dropout < 1.0, "config: attention_dropout must lie in [0, 1), got ",
           attention_dropout);
}

bool SceneGlueConfig::SameArchitecture(const SceneGlueConfig& o) const {
  return descriptor_dim == o.descriptor_dim && Width() == o.Width() && depths == o.depths && num_heads == o.num_heads &&
         x_ratio == o.x_ratio && m_ratio == o.m_ratio && mlp_ratio == o.mlp_ratio &&
         num_group_tokens == o.num_group_tokens && keypoint_encoder == o.keypoint_encoder && attention == o.attention &&
         position_encoder == o.position_encoder && visibility_decoder == o.visibility_decoder;
}

SceneGlueConfig SceneGlueConfig::FromJson(const std::string& json_text, const std::string& source) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    SG_THROW(source, ": the model config is not valid JSON: ", e.what());
  }
  SG_CHECK(json.is_object(), source, ": the model config is not a JSON object");
  SceneGlueConfig config;
  const std::map<std::string, std::function<void(const nlohmann::json&, const std::string&)>> readers = {
      {"descriptor_dim", [&](auto& v, auto& k) { Read(v, k, source, &config.descriptor_dim); }},
      {"embed_dim", [&](auto& v, auto& k) { Read(v, k, source, &config.embed_dim); }},
      {"depths", [&](auto& v, auto& k) { Read(v, k, source, &config.depths); }},
      {"num_heads", [&](auto& v, auto& k) { Read(v, k, source, &config.num_heads); }},
      {"x_ratio", [&](auto& v, auto& k) { Read(v, k, source, &config.x_ratio); }},
      {"m_ratio", [&](auto& v, auto& k) { Read(v, k, source, &config.m_ratio); }},
      {"mlp_ratio", [&](auto& v, auto& k) { Read(v, k, source, &config.mlp_ratio); }},
      {"sinkhorn_iterations", [&](auto& v, auto& k) { Read(v, k, source, &config.sinkhorn_iterations); }},
      {"match_threshold", [&](auto& v, auto& k) { Read(v, k, source, &config.match_threshold); }},
      {"num_group_tokens", [&](auto& v, auto& k) { Read(v, k, source, &config.num_group_tokens); }},
      {"num_output_groups", [&](auto& v, auto& k) { Read(v, k, source, &config.num_output_groups); }},
      {"attention_dropout", [&](auto& v, auto& k) { Read(v, k, source, &config.attention_dropout); }},
      {"hard_assignment", [&](auto& v, auto& k) { Read(v, k, source, &config.hard_assignment); }},
      {"hard_score", [&](auto& v, auto& k) { Read(v, k, source, &config.hard_score); }},
      {"keypoint_encoder", [&](auto& v, auto& k) { Read(v, k, source, &config.keypoint_encoder); }},
      {"attention", [&](auto& v, auto& k) { Read(v, k, source, &config.attention); }},
      {"position_encoder", [&](auto& v, auto& k) { Read(v, k, source, &config.position_encoder); }},
      {"visibility_decoder", [&](auto& v, auto& k) { Read(v, k, source, &config.visibility_decoder); }},
  };
  for (auto it = json.begin(); it != json.end(); ++it) {
    auto reader = readers.find(it.key());
    SG_CHECK(reader != readers.end(), source, ": unknown model config key '", it.key(), "'");
    reader->second(it.value(), it.key());
  }
  try {
    config.Check();
  } catch (const Error& e) {
    SG_THROW(source, ": ", e.what());
  }
  return config;
}

std::string SceneGlueConfig::ToJson() const {
  nlohmann::ordered_json json = {
      {"attention_dropout", attention_dropout},
      {"depths", depths},
      {"descriptor_dim", descriptor_dim},
      {"embed_dim", embed_dim},
      {"hard_assignment", hard_assignment},
      {"hard_score", hard_score},
      {"keypoint_encoder", keypoint_encoder},
      {"m_ratio", m_ratio},
      {"match_threshold", match_threshold},
      {"mlp_ratio", mlp_ratio},
      {"num_group_tokens", num_group_tokens},
      {"num_heads", num_heads},
      {"num_output_groups", num_output_groups},
      {"sinkhorn_iterations", sinkhorn_iterations},
      {"x_ratio", x_ratio},
  };
  // Extensions only when they differ from the official model, so official
  // configs round-trip unchanged.
  if (attention != "parallel") json["attention"] = attention;
  if (position_encoder != "wave") json["position_encoder"] = position_encoder;
  if (!visibility_decoder) json["visibility_decoder"] = false;
  return json.dump();
}

}  // namespace sceneglue
