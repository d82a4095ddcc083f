// `sceneglue match`: match the pairs of an HLoc pair file with SceneGlue or
// nearest neighbours into an HLoc-layout matches.h5, resumable and crash-safe.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/match.h"

namespace sceneglue {

void RegisterMatchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("match", "Match the image pairs of a pair file into matches.h5");
  auto o = std::make_shared<MatchOptions>();
  AddPairsFileOption(cmd, o->pairs, "HLoc pair file: 'name0 name1' per line")->required();
  AddFeaturesFileOption(cmd, o->features, "features.h5 of the first names")->required();
  cmd->add_option("--features-ref", o->features_ref, "features.h5 of the second names (default: --features)")
      ->check(CLI::ExistingFile);
  AddPairMatcherOptions(cmd, *o);
  cmd->add_option("--distance", o->distance, "nn: max descriptor distance (0: off; HLoc NN-superpoint: 0.7)")
      ->check(CLI::Range(0.0, 2.0));
  cmd->add_flag("--no-mutual", o->no_mutual, "nn: drop the mutual check");
  cmd->add_flag("--flann", o->flann, "nn: approximate search with FLANN k-d trees (large keypoint sets)");
  cmd->add_option("--cache-images", o->cache_images, "Images kept in memory per features file")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output matches.h5 (existing pairs are kept and skipped)")->required();
  AddWorkerOption(cmd, o->worker, "match this worker's share of the pairs into OUT's .wKofN file; then `sceneglue merge`");
  AddShardSizeOption(cmd, o->shard_size);
  cmd->callback([o] { RunMatch(*o); });
}

}  // namespace sceneglue
