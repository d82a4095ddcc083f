// `sceneglue`: one executable, one subcommand per pipeline job.
#include <iostream>

#include "apps/commands.h"
#include "sceneglue/version.h"
#include "util/error.h"

int main(int argc, char** argv) {
  CLI::App app{"SceneGlue-C++: SceneGlue feature matching, COLMAP SfM and visual localization"};
  app.set_version_flag("--version", std::string("sceneglue ") + SCENEGLUE_VERSION);
  app.require_subcommand(1);
  sceneglue::RegisterModelInfoCommand(app);
  sceneglue::RegisterDemoCommand(app);
  sceneglue::RegisterMatchingDemoCommand(app);
  sceneglue::RegisterSfmCommands(app);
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
  sceneglue::RegisterMergeCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version exit 0; every bad argument is an error like any other: 1.
    return app.exit(e) == 0 ? 0 : 1;
  } catch (const sceneglue::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
