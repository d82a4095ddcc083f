// `sceneglue extract`: local features of every image of a folder tree (or an
// image list) into an HLoc-layout features.h5, resumable and crash-safe.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/extract.h"

namespace sceneglue {

void RegisterExtractCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("extract", "Extract local features of a folder of images into features.h5");
  auto o = std::make_shared<ExtractOptions>();
  AddImagesDirOption(cmd, o->images, "Image root folder (listed recursively)")->required();
  AddImageListOption(cmd, o->image_list, "Only these images (paths relative to --images, one per line)");
  cmd->add_option("--conf", o->conf, "Extractor")->check(CLI::IsMember(ExtractorConfNames()))->capture_default_str();
  AddWeightsOption(cmd, o->weights, "Weights for superpoint_ms");
  AddMaxKeypointsOption(cmd, o->max_keypoints, -1, 1 << 20, "Strongest keypoints kept per image (-1: all)");
  AddResizeMaxOption(cmd, o->resize_max);
  AddSiftContrastThresholdOption(cmd, o->sift_contrast_threshold);
  cmd->add_flag("--resize-force", o->resize_force, "Also upscale images smaller than --resize-max");
  cmd->add_flag("--apply-exif-orientation", o->exif, "Rotate images by their EXIF orientation (default: ignore it, as COLMAP does)");
  cmd->add_option("--out", o->out, "Output features.h5 (existing images are kept and skipped)")->required();
  AddShardSizeOption(cmd, o->shard_size);
  AddWorkerOption(cmd, o->worker, "extract this worker's share into OUT's .wKofN file; then `sceneglue merge`");
  cmd->callback([o] { RunExtract(*o); });
}

}  // namespace sceneglue
