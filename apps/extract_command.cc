// `sceneglue extract`: local features of every image of a folder tree (or an
// image list) into an HLoc-layout features.h5, resumable and crash-safe.
#include <algorithm>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/pipeline_steps.h"
#include "features/feature_file.h"
#include "features/image_list.h"
#include "features/sift_extractor.h"
#include "matcher/superpoint_extractor.h"
#include "storage/sharded_h5_writer.h"
#include "storage/worker_output.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"

namespace sceneglue {
namespace {

std::unique_ptr<FeatureExtractor> MakeExtractor(const ExtractOptions& o) {
  if (o.conf == "sift") {
    SiftOptions options;
    options.max_keypoints = o.max_keypoints;
    if (o.resize_max >= 0) options.resize_max = o.resize_max;
    options.resize_force = o.resize_force;
    return std::make_unique<SiftExtractor>(options);
  }
  SuperPointExtractorOptions options;
  options.weights_path = o.weights;
  options.max_keypoints = o.max_keypoints;
  if (o.resize_max >= 0) options.resize_max = o.resize_max;
  options.resize_force = o.resize_force;
  return std::make_unique<SuperPointExtractor>(options);
}

}  // namespace

size_t ExtractFeatures(const ExtractOptions& options) {
  CheckOutputIsNotAnInput("--out", options.out, {{"--image-list", options.image_list}, {"--weights", options.weights}});
  const std::vector<std::string> images =
      options.image_list.empty() ? ListImages(options.images) : ReadImageList(options.image_list);
  SG_CHECK(!images.empty(), options.images, ": no images found (jpg, jpeg, png, ppm, pgm, bmp, tif)");
  const std::unique_ptr<FeatureExtractor> extractor = MakeExtractor(options);
  const WorkerSlot slot = ParseWorkerSlot(options.worker);
  std::unique_ptr<WorkerSegments> segments;
  std::string write_path = options.out;
  size_t owned = images.size();
  if (slot.IsSplit()) {
    segments = std::make_unique<WorkerSegments>(slot.WorkerOutputPath(options.out), kFeatureMarker);
    write_path = segments->NextPath();
    owned = 0;
    for (const std::string& name : images) owned += slot.Owns(name);
  }
  std::vector<std::string> todo;
  for (const std::string& name : images) {
    if (slot.Owns(name) && !(segments && segments->Contains(name))) todo.push_back(name);
  }
  if (segments && todo.empty()) {
    std::cout << "worker " << slot.ToString() << " (" << slot.source << "): all " << owned << " of its images are in "
              << segments->Complete().size() << " segment(s) of " << slot.WorkerOutputPath(options.out) << "\n";
    return segments->NumItems();
  }
  ShardedWriterOptions shard_options;
  shard_options.items_per_shard = options.shard_size;
  shard_options.options_signature = extractor->Name() + " " + extractor->OptionsJson();
  ShardedH5Writer writer(write_path, kFeatureMarker, shard_options);
  todo.erase(std::remove_if(todo.begin(), todo.end(), [&](const std::string& n) { return writer.IsDone(n); }), todo.end());
  std::cout << "extracting " << extractor->Name() << " from " << todo.size() << " images ("
            << owned - todo.size() << " already in " << (segments ? "this worker's output" : options.out) << ")"
            << (segments ? " as worker " + slot.ToString() + " (" + slot.source + ") into " + write_path : "") << "\n";
  if (todo.empty()) {
    std::cout << "nothing to extract\n";
    return writer.Finish();
  }
  const std::map<std::string, std::string> attributes = {{"extractor", extractor->Name()},
                                                         {"options", extractor->OptionsJson()}};
  ProgressReporter progress("extract", todo.size(), "images");
  size_t keypoints = 0;
  for (const std::string& name : todo) {
    const ImageFeatures features = extractor->Extract(ReadGrayImage(options.images + "/" + name, options.exif));
    WriteImageFeatures(writer.ShardFile(), name, features, attributes);
    writer.Committed(name);
    keypoints += features.Size();
    progress.Advance();
    MaybeAbortForTest(progress.Done());
  }
  const double seconds = progress.Finish();
  std::cout << "writing " << write_path << "\n";
  const size_t total = writer.Finish() + (segments ? segments->NumItems() : 0);
  std::cout << "done: " << todo.size() << " images extracted in " << FormatDuration(seconds) << " ("
            << (todo.empty() ? 0 : keypoints / todo.size()) << " keypoints per image); " << total
            << " images in the file\n";
  return total;
}

void RegisterExtractCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("extract", "Extract local features of a folder of images into features.h5");
  auto o = std::make_shared<ExtractOptions>();
  cmd->add_option("--images", o->images, "Image root folder (listed recursively)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--image-list", o->image_list, "Only these images (paths relative to --images, one per line)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--conf", o->conf, "Extractor")->check(CLI::IsMember({"sift", "superpoint_ms"}))->capture_default_str();
  cmd->add_option("--weights", o->weights, "Weights for superpoint_ms");
  cmd->add_option("--max-keypoints", o->max_keypoints, "Strongest keypoints kept per image (-1: all)")
      ->check(CLI::Range(-1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--resize-max", o->resize_max, "Long-side limit in pixels (0: none; default: sift 1600, superpoint_ms 1024)")
      ->check(CLI::Range(-1, 1 << 16));
  cmd->add_flag("--resize-force", o->resize_force, "Also upscale images smaller than --resize-max");
  cmd->add_flag("--apply-exif-orientation", o->exif, "Rotate images by their EXIF orientation (default: ignore it, as COLMAP does)");
  cmd->add_option("--out", o->out, "Output features.h5 (existing images are kept and skipped)")->required();
  cmd->add_option("--shard-size", o->shard_size, "Items per committed shard: a kill loses at most this many")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--worker", o->worker,
                  "Cluster worker K/N (K from 0) or auto (Slurm array/srun, Open MPI or PMI variables): extract this "
                  "worker's share into OUT's .wKofN file; then `sceneglue merge`");
  cmd->callback([o] { ExtractFeatures(*o); });
}

}  // namespace sceneglue
