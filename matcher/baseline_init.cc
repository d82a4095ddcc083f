#include "matcher/baseline_init.h"

#include <cmath>
#include <regex>

#include "util/error.h"

namespace sceneglue {
namespace {

// The last layer of each residual branch, by official key (Sequential index).
const std::regex kResidualBranchOutput(
    R"(^(wave_kenc\.merge\.3|gnn\.PF\.blocks\.\d+\.(mlp|self_attn\.mlp|cross_attn\.mlp)\.3)\.(weight|bias)$)");
const std::regex kKeypointEncoderLayer(R"(^kenc\.encoder\.(\d+)\.(weight|bias)$)");

}  // namespace

void BaselineInitOptions::Check() const {
  SG_CHECK(temperature > 0 && std::isfinite(temperature), "baseline init: temperature must be > 0, got ", temperature);
  SG_CHECK(std::isfinite(dustbin_similarity), "baseline init: dustbin similarity must be finite");
}

int InitializeAsDescriptorBaseline(SceneGlueModelImpl& model, const BaselineInitOptions& options) {
  options.Check();
  torch::NoGradGuard no_grad;
  auto params = model.named_parameters();
  int set = 0;
  // The keypoint MLP (ablation) ends at its highest Sequential index.
  int last_kenc_layer = -1;
  for (const auto& item : params) {
    std::smatch m;
    if (std::regex_match(item.key(), m, kKeypointEncoderLayer))
      last_kenc_layer = std::max(last_kenc_layer, std::stoi(m[1]));
  }
  bool has_final_proj = false, has_bin_score = false;
  const int64_t width = model.Config().Width();
  for (auto& item : params) {
    const std::string& key = item.key();
    torch::Tensor& p = item.value();
    std::smatch m;
    if (std::regex_match(key, kResidualBranchOutput) ||
        (std::regex_match(key, m, kKeypointEncoderLayer) && std::stoi(m[1]) == last_kenc_layer)) {
      p.zero_();
      ++set;
    } else if (key == "final_proj.weight") {
      // [C x C x 1]: scores <a d0, a d1> / sqrt(C) = S / temperature.
      const double a = std::sqrt(std::sqrt(static_cast<double>(width)) / options.temperature);
      p.zero_();
      p.select(2, 0).copy_(torch::eye(width, p.options()) * a);
      has_final_proj = true;
      ++set;
    } else if (key == "final_proj.bias" || key == "input_proj.bias") {
      p.zero_();
      ++set;
    } else if (key == "input_proj.weight") {
      // [C x D x 1]: the first min(C, D) channels pass through unchanged.
      p.zero_();
      const int64_t n = std::min(p.size(0), p.size(1));
      p.select(2, 0).slice(0, 0, n).slice(1, 0, n).copy_(torch::eye(n, p.options()));
      ++set;
    } else if (key == "bin_score") {
      p.fill_(options.dustbin_similarity / options.temperature);
      has_bin_score = true;
      ++set;
    }
  }
  SG_CHECK(has_final_proj && has_bin_score, "baseline init: the model has no final_proj or bin_score");
  return set;
}

}  // namespace sceneglue
