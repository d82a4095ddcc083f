// `sceneglue model-info --weights F`: config and parameter counts per module;
// with --set-match-threshold T --out G, a copy whose default threshold is T.
#include <iomanip>
#include <iostream>

#include "apps/commands.h"
#include "matcher/sceneglue_matcher.h"
#include "matcher/weights_file_edit.h"
#include "util/error.h"

namespace sceneglue {

void RegisterModelInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("model-info", "Print a weights file's config and parameter counts per module");
  auto weights = std::make_shared<std::string>();
  cmd->add_option("--weights", *weights, "SceneGlue or SuperPoint-MS safetensors file")
      ->required()
      ->check(CLI::ExistingFile);
  auto threshold = std::make_shared<double>(-1.0);
  auto out = std::make_shared<std::string>();
  cmd->add_option("--set-match-threshold", *threshold,
                  "Write --out with this default match threshold (e.g. chosen on a validation split)");
  cmd->add_option("--out", *out, "Output weights file for --set-match-threshold (may equal --weights)");
  cmd->callback([weights, threshold, out] {
    if (*threshold >= 0 || !out->empty()) {
      SG_CHECK(*threshold >= 0 && !out->empty(), "model-info: --set-match-threshold and --out go together");
      SetMatchThreshold(*weights, *out, *threshold);
      std::cout << "wrote " << *out << " (match_threshold " << *threshold << ")\n";
      return;
    }
    const ModelSummary summary = SummarizeModelFile(*weights);
    std::cout << "file:    " << *weights << "\n"
              << "kind:    " << summary.kind << "\n"
              << "config:  " << summary.config_json << "\n";
    for (const auto& [key, value] : summary.metadata) std::cout << "meta:    " << key << " = " << value << "\n";
    std::cout << "parameters per module:\n";
    for (const auto& [module, count] : summary.parameters_per_module) {
      std::cout << "  " << std::left << std::setw(24) << module << std::right << std::setw(12) << count << "\n";
    }
    std::cout << "  " << std::left << std::setw(24) << "total" << std::right << std::setw(12)
              << summary.total_parameters << "\n"
              << "buffers: " << summary.buffer_elements << " elements (BatchNorm statistics)\n";
  });
}

}  // namespace sceneglue
