// `sceneglue extract`: local features of every image of a folder tree (or an
// image list) into an HLoc-layout features.h5, resumable and crash-safe.
#include <algorithm>
#include <iostream>
#include <memory>

#include "features/feature_file.h"
#include "features/image_list.h"
#include "features/sift_extractor.h"
#include "matcher/superpoint_extractor.h"
#include "pipelines/extract.h"
#include "pipelines/option_vocabulary.h"
#include "pipelines/test_hooks.h"
#include "storage/sharded_h5_writer.h"
#include "storage/worker_output.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"

namespace sceneglue {

std::unique_ptr<FeatureExtractor> MakeExtractor(const ExtractOptions& o) {
  if (o.conf == ExtractorConf::kSift) {
    SiftOptions options;
    options.max_keypoints = o.max_keypoints;
    if (o.resize_max >= 0) options.resize_max = o.resize_max;
    options.resize_force = o.resize_force;
    if (o.sift_contrast_threshold >= 0) options.contrast_threshold = o.sift_contrast_threshold;
    return std::make_unique<SiftExtractor>(options);
  }
  SuperPointExtractorOptions options;
  options.weights_path = o.weights;
  options.max_keypoints = o.max_keypoints;
  if (o.resize_max >= 0) options.resize_max = o.resize_max;
  options.resize_force = o.resize_force;
  return std::make_unique<SuperPointExtractor>(options);
}

void ExtractOptions::Check() const {
  SG_CHECK(!images.empty(), "extract: --images is required");
  SG_CHECK(!out.empty(), "extract: --out is required");
  SG_CHECK(max_keypoints == -1 || max_keypoints > 0, "extract: --max-keypoints must be > 0 or -1 (all), got ",
           max_keypoints);
  SG_CHECK(resize_max >= -1, "extract: --resize-max must be >= 0 (or -1: the extractor's default), got ", resize_max);
  SG_CHECK(sift_contrast_threshold == -1 || sift_contrast_threshold > 0,
           "extract: --sift-contrast-threshold must be > 0 (or -1: the extractor's default), got ",
           sift_contrast_threshold);
  SG_CHECK(shard_size >= 1, "extract: --shard-size must be >= 1");
}

ExtractSummary RunExtract(const ExtractOptions& options) {
  options.Check();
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
    return {segments->NumItems(), 0, 0.0};
  }
  ShardedWriterOptions shard_options;
  shard_options.items_per_shard = options.shard_size;
  shard_options.options_signature = extractor->Name() + " " + extractor->OptionsJson();
  ShardedH5Writer writer(write_path, kFeatureMarker, shard_options);
  todo.erase(std::remove_if(todo.begin(), todo.end(), [&](const std::string& n) { return writer.IsDone(n); }),
             todo.end());
  std::cout << "extracting " << extractor->Name() << " from " << todo.size() << " images (" << owned - todo.size()
            << " already in " << (segments ? "this worker's output" : options.out) << ")"
            << (segments ? " as worker " + slot.ToString() + " (" + slot.source + ") into " + write_path : "") << "\n";
  if (todo.empty()) {
    std::cout << "nothing to extract\n";
    return {writer.Finish(), 0, 0.0};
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
  return {total, todo.size(), seconds};
}

}  // namespace sceneglue
