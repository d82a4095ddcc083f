#include "apps/option_registrars.h"

namespace sceneglue {

std::string ChoicesText(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : " | ") + name;
  return text;
}

namespace {

constexpr int kMaxPairsPerImage = 100000;

}  // namespace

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

CLI::Option* AddImageListOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--image-list", path, help)->check(CLI::ExistingFile);
}

CLI::Option* AddReferenceModelOption(CLI::App* cmd, std::string& path, const std::string& help) {
  return cmd->add_option("--reference", path, help)->check(CLI::ExistingDirectory);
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

CLI::Option* AddCameraModeOption(CLI::App* cmd, std::string& camera_mode) {
  return cmd->add_option("--camera-mode", camera_mode, ChoicesText(CameraModeNames()))
      ->check(CLI::IsMember(CameraModeNames()))
      ->capture_default_str();
}

CLI::Option* AddIntrinsicsOption(CLI::App* cmd, std::string& intrinsics, const std::string& help) {
  return cmd->add_option("--intrinsics", intrinsics, help)->check(CLI::ExistingFile);
}

CLI::Option* AddColmapBinaryOption(CLI::App* cmd, std::string& colmap, const std::string& help) {
  return cmd->add_option("--colmap", colmap, help);
}

CLI::Option* AddVerificationOption(CLI::App* cmd, std::string& verification,
                                   const std::vector<VerificationMethod>& allowed, const std::string& help) {
  return cmd->add_option("--verification", verification, help)
      ->check(CLI::IsMember(VerificationMethodNames(allowed)))
      ->capture_default_str();
}

CLI::Option* AddMapperOption(CLI::App* cmd, std::string& mapper) {
  return cmd->add_option("--mapper", mapper, ChoicesText(MapperKindNames()))
      ->check(CLI::IsMember(MapperKindNames()))
      ->capture_default_str();
}

CLI::Option* AddNumMatchedOption(CLI::App* cmd, int& num_matched, const std::string& help) {
  return cmd->add_option("--num-matched", num_matched, help)->check(CLI::Range(1, kMaxPairsPerImage))->capture_default_str();
}

CLI::Option* AddLoopClosureOption(CLI::App* cmd, int& loop_closure, const std::string& help) {
  return cmd->add_option("--loop-closure", loop_closure, help)->check(CLI::Range(0, kMaxPairsPerImage));
}

CLI::Option* AddWorkerOption(CLI::App* cmd, std::string& worker, const std::string& what) {
  return cmd->add_option("--worker", worker,
                         "Cluster worker K/N (K from 0) or auto (Slurm array/srun, Open MPI or PMI variables): " + what);
}

CLI::Option* AddShardSizeOption(CLI::App* cmd, size_t& shard_size) {
  return cmd->add_option("--shard-size", shard_size, "Items per committed shard: a kill loses at most this many")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
}

}  // namespace sceneglue
