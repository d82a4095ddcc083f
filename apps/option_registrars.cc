#include "apps/option_registrars.h"

namespace sceneglue {

CLI::Option* AddFeaturesFileOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--features", path, help)->check(CLI::ExistingFile);
}

CLI::Option* AddMatchesFileOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--matches", path, help)->check(CLI::ExistingFile);
}

CLI::Option* AddPairsFileOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--pairs", path, help)->check(CLI::ExistingFile);
}

CLI::Option* AddImagesDirOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--images", path, help)->check(CLI::ExistingDirectory);
}

CLI::Option* AddGtModelOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--gt-model", path, help)->check(CLI::ExistingDirectory);
}

CLI::Option* AddGtStrechaOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--gt-strecha", path, help)->check(CLI::ExistingDirectory);
}

CLI::Option* AddModelFormatOption(CLI::App* cmd, std::string& format) {
  return cmd->add_option("--format", format, "bin | txt")->check(CLI::IsMember({"bin", "txt"}))->capture_default_str();
}

CLI::Option* AddIntrinsicsOption(CLI::App* cmd, std::string& intrinsics, const std::string& help) {
  return cmd->add_option("--intrinsics", intrinsics, help)->check(CLI::ExistingFile);
}

CLI::Option* AddColmapBinaryOption(CLI::App* cmd, std::string& colmap, const std::string& help) {
  return cmd->add_option("--colmap", colmap, help);
}

}  // namespace sceneglue
