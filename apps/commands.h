// The `sceneglue` subcommands; each registers itself on the root CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace sceneglue {

void RegisterModelInfoCommand(CLI::App& app);
void RegisterDemoCommand(CLI::App& app);
void RegisterMatchingDemoCommand(CLI::App& app);
void RegisterSfmCommand(CLI::App& app);
void RegisterImportCommand(CLI::App& app);
void RegisterPairsCommand(CLI::App& app);
void RegisterTriangulateCommand(CLI::App& app);
void RegisterEvalModelCommand(CLI::App& eval);
void RegisterColmapMatchCommand(CLI::App& app);
void RegisterBatchCommand(CLI::App& app);
void RegisterLocalizeCommand(CLI::App& app);
void RegisterLocalizeInlocCommand(CLI::App& app);
void RegisterConvertCommand(CLI::App& app);
void RegisterEvalLocalizationCommand(CLI::App& eval);
void RegisterEvalRelposeCommands(CLI::App& eval);
void RegisterExtractCommand(CLI::App& app);
void RegisterMatchCommand(CLI::App& app);
void RegisterVizCommand(CLI::App& app);
void RegisterEvalCommand(CLI::App& app);
void RegisterTrainCommand(CLI::App& app);
void RegisterTrainPairsCommand(CLI::App& app);
void RegisterRefineCommand(CLI::App& app);
void RegisterMergeCommand(CLI::App& app);
void RegisterBenchCommand(CLI::App& app);
void RegisterReportCommand(CLI::App& app);

}  // namespace sceneglue
