// `sceneglue`: one executable, one subcommand per pipeline job.
#include <iostream>

#include "apps/cli_suggestions.h"
#include "apps/commands.h"
#include "sceneglue/version.h"
#include "util/command_line.h"
#include "util/error.h"
#include "util/input_limits.h"

int main(int argc, char** argv) {
  sceneglue::SetCommandLine(argc, argv);
  CLI::App app{"SceneGlue-C++: SceneGlue feature matching, COLMAP SfM and visual localization"};
  app.set_version_flag("--version", std::string("sceneglue ") + SCENEGLUE_VERSION);
  app.require_subcommand(1);
  // Limits on sizes read from input files, for every command (given before or
  // after the subcommand's name).
  app.fallthrough();
  auto add_limit = [&app](const char* name, int64_t sceneglue::InputLimits::*field, const char* help) {
    app.add_option_function<int64_t>(
           name,
           [field](int64_t value) {
             sceneglue::InputLimits limits = sceneglue::GetInputLimits();
             limits.*field = value;
             sceneglue::SetInputLimits(limits);
           },
           help)
        ->group("Input limits");
  };
  add_limit("--max-image-pixels", &sceneglue::InputLimits::max_image_pixels,
            "Refuse images larger than this (default 134217728 = 2^27, e.g. 16384 x 8192)");
  add_limit("--max-dataset-bytes", &sceneglue::InputLimits::max_dataset_bytes,
            "Refuse HDF5 datasets and MAT variables larger than this (default 2147483648 = 2 GiB)");
  sceneglue::RegisterModelInfoCommand(app);
  sceneglue::RegisterDemoCommand(app);
  sceneglue::RegisterMatchingDemoCommand(app);
  sceneglue::RegisterSfmCommand(app);
  sceneglue::RegisterImportCommand(app);
  sceneglue::RegisterPairsCommand(app);
  sceneglue::RegisterTriangulateCommand(app);
  sceneglue::RegisterColmapMatchCommand(app);
  sceneglue::RegisterBatchCommand(app);
  sceneglue::RegisterLocalizeCommand(app);
  sceneglue::RegisterLocalizeInlocCommand(app);
  sceneglue::RegisterConvertCommand(app);
  sceneglue::RegisterExtractCommand(app);
  sceneglue::RegisterMatchCommand(app);
  sceneglue::RegisterVizCommand(app);
  sceneglue::RegisterEvalCommand(app);
  sceneglue::RegisterTrainCommand(app);
  sceneglue::RegisterTrainPairsCommand(app);
  sceneglue::RegisterRefineCommand(app);
  sceneglue::RegisterMergeCommand(app);
  sceneglue::RegisterBenchCommand(app);
  sceneglue::RegisterReportCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version exit 0; every bad argument is an error like any other: 1.
    const int code = app.exit(e);
    if (code != 0) {
      const std::string hint = sceneglue::SuggestForCommandLine(app, std::vector<std::string>(argv + 1, argv + argc));
      if (!hint.empty()) std::cerr << "error: " << hint << "\n";
    }
    return code == 0 ? 0 : 1;
  } catch (const sceneglue::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
