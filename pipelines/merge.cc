// `sceneglue merge`: the outputs of N cluster workers (`extract` / `match`
// with --worker K/N) as one features.h5 / matches.h5, checked against the
// image or pair list. The merged file links the workers' items (no data is
// copied; storage/worker_output.h), so merging again after a rerun costs only
// what is new, and a kill at any moment leaves the previous merged file.
#include "pipelines/merge.h"
#include "pipelines/option_vocabulary.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <unordered_set>
#include "features/feature_file.h"
#include "features/image_list.h"
#include "features/match_file.h"
#include "pairs/pair_file.h"
#include "storage/item_manifest.h"
#include "storage/worker_output.h"
#include "util/error.h"
#include "util/progress.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMissingShown = 5;

// "keypoints" (features) or "matches0" (matches), from worker 0's first segment.
std::string DetectMarker(const MergeOptions& o) {
  WorkerSlot slot;
  slot.count = o.workers;
  const std::string first = slot.WorkerOutputPath(o.out);
  SG_CHECK(fs::exists(first), "merge: worker 0/", o.workers, " has no output (", first, ")");
  const H5File file(first, H5Mode::kReadOnly);
  bool features = false, matches = false;
  const auto items = ReadItemManifest(first);
  if (items && !items->empty()) {  // one item tells (listing a big file takes seconds)
    features = file.Exists(items->front() + "/" + kFeatureMarker);
    matches = file.Exists(items->front() + "/" + kMatchMarker);
  } else {
    features = !file.GroupsContaining(kFeatureMarker).empty();
    matches = !file.GroupsContaining(kMatchMarker).empty();
  }
  SG_CHECK(features != matches, "merge: ", first, " holds ",
           features ? "both features and matches" : "neither features nor matches");
  return features ? kFeatureMarker : kMatchMarker;
}

void ReportMissing(const std::vector<std::string>& missing, const std::string& what, const std::string& list) {
  if (missing.empty()) return;
  std::string shown;
  for (size_t i = 0; i < std::min(missing.size(), kMissingShown); ++i) shown += (i ? ", " : "") + missing[i];
  SG_THROW("merge: ", missing.size(), " ", what, " of ", list, " are in no worker output (", shown,
           missing.size() > kMissingShown ? ", ..." : "", "): rerun those workers");
}

}  // namespace

void MergeOptions::Check() const {
  SG_CHECK(!out.empty(), "merge: --out is required");
  SG_CHECK(workers >= 1, "merge: --workers must be >= 1, got ", workers);
}

void RunMerge(const MergeOptions& o) {
  o.Check();
  const std::string marker = DetectMarker(o);
  ProgressReporter timer("merge", 1, "files");
  const MergeStats stats = MergeWorkerOutputs(o.out, o.workers, marker);
  const double seconds = timer.ElapsedSeconds();
  std::cout << "merged " << stats.segments << " segment files of " << o.workers << " workers into " << o.out << ": "
            << stats.items << " " << (marker == kMatchMarker ? "pairs" : "images") << " (" << stats.new_items
            << " new) in " << FormatDuration(seconds) << "\n";
  std::vector<std::string> missing;
  if (!o.pairs.empty()) {
    SG_CHECK(marker == kMatchMarker, "merge: --pairs checks matches, but the workers wrote features");
    const std::vector<std::string> items = ListItems(o.out, marker);
    const std::unordered_set<std::string> have(items.begin(), items.end());
    for (const auto& [a, b] : CleanPairs(ReadPairsFile(o.pairs), nullptr)) {
      if (!have.count(PairKey(a, b)) && !have.count(PairKey(b, a))) missing.push_back(a + " " + b);
    }
    ReportMissing(missing, "pairs", o.pairs);
    std::cout << "every pair of " << o.pairs << " is in " << o.out << "\n";
  }
  if (!o.images.empty() || !o.image_list.empty()) {
    SG_CHECK(marker == kFeatureMarker, "merge: --images / --image-list check features, but the workers wrote matches");
    const std::vector<std::string> names = o.image_list.empty() ? ListImages(o.images) : ReadImageList(o.image_list);
    const std::vector<std::string> items = ListItems(o.out, marker);
    const std::unordered_set<std::string> have(items.begin(), items.end());
    for (const std::string& name : names) {
      if (!have.count(name)) missing.push_back(name);
    }
    ReportMissing(missing, "images", o.image_list.empty() ? o.images : o.image_list);
    std::cout << "every image of " << (o.image_list.empty() ? o.images : o.image_list) << " is in " << o.out << "\n";
  }
}

}  // namespace sceneglue
