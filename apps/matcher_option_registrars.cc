// The shared CLI options of matchers and of match evaluation (declared in
// apps/option_registrars.h with the others; split from option_registrars.cc
// to keep files small).
#include "apps/option_registrars.h"

#include "matcher/inference_engine.h"
#include "matcher/visibility_pruning.h"
#include "pipelines/match.h"
#include "training/training_pairs.h"

namespace sceneglue {
namespace {

constexpr int kMaxThreads = 1024;

}  // namespace

CLI::Option* AddMatcherOption(CLI::App* cmd, std::string& matcher) {
  return cmd->add_option("--matcher", matcher, JoinChoices(MatcherKindNames(), " | "))
      ->check(CLI::IsMember(MatcherKindNames()))
      ->capture_default_str();
}

CLI::Option* AddWeightsOption(CLI::App* cmd, std::string& weights, const std::string& help) {
  return cmd->add_option("--weights", weights, help);
}

CLI::Option* AddPrecisionOption(CLI::App* cmd, std::string& precision) {
  return cmd->add_option("--precision", precision, "SceneGlue precision: " + JoinChoices(PrecisionChoiceNames(), " | "))
      ->check(CLI::IsMember(PrecisionChoiceNames()))
      ->capture_default_str();
}

CLI::Option* AddMatchThresholdOption(CLI::App* cmd, double& threshold, const std::string& help) {
  return cmd->add_option("--match-threshold", threshold, help)->check(CLI::Range(0.0, 1.0));
}

CLI::Option* AddRatioOption(CLI::App* cmd, double& ratio, const std::string& help) {
  return cmd->add_option("--ratio", ratio, help)->check(CLI::Range(0.0, 1.0))->capture_default_str();
}

CLI::Option* AddThreadsOption(CLI::App* cmd, int& threads, const std::string& help) {
  return cmd->add_option("--threads", threads, help)->check(CLI::Range(0, kMaxThreads))->capture_default_str();
}

CLI::Option* AddSamplerOption(CLI::App* cmd, std::string& sampler, const std::string& help) {
  return cmd->add_option("--sampler", sampler, help)
      ->check(CLI::IsMember(TrainingPairPresetNames()))
      ->capture_default_str();
}

CLI::Option* AddCorrectMatchThresholdOption(CLI::App* cmd, double& threshold_px) {
  return cmd->add_option("--threshold", threshold_px, "Correct-match threshold, pixels")->capture_default_str();
}

CLI::Option* AddEngineOption(CLI::App* cmd, std::string& engine) {
  return cmd
      ->add_option("--engine", engine,
                   "SceneGlue inference: fast (fused attention and Sinkhorn) | reference (libtorch throughout)")
      ->check(CLI::IsMember(InferenceEngineNames()))
      ->capture_default_str();
}

CLI::Option* AddPruneVisibilityOption(CLI::App* cmd, double& min_visibility) {
  return cmd
      ->add_option("--prune-visibility", min_visibility,
                   "SceneGlue: after half the layers, drop keypoints whose --prune-signal is below this from the rest "
                   "(they come back unmatched; 0: off; assignment: 0.003-0.01, docs/BENCHMARKS.md)")
      ->check(CLI::Range(0.0, 0.999))
      ->capture_default_str();
}

CLI::Option* AddPruneSignalOption(CLI::App* cmd, std::string& signal) {
  return cmd
      ->add_option("--prune-signal", signal,
                   "What --prune-visibility thresholds: assignment (the dual softmax of the intermediate features' "
                   "similarities) | visibility (the visibility decoder on them)")
      ->check(CLI::IsMember(PruningSignalNames()))
      ->capture_default_str();
}

CLI::Option* AddMaxKeypointsOption(CLI::App* cmd, int& max_keypoints, int min, int max, const std::string& help) {
  return cmd->add_option("--max-keypoints", max_keypoints, help)->check(CLI::Range(min, max))->capture_default_str();
}

}  // namespace sceneglue
