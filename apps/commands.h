// The `sceneglue` subcommands; each registers itself on the root CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace sceneglue {

void RegisterModelInfoCommand(CLI::App& app);
void RegisterDemoCommand(CLI::App& app);

}  // namespace sceneglue
