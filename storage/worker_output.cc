#include "storage/worker_output.h"

#include <filesystem>
#include <map>

#include "storage/h5_file.h"
#include "storage/item_manifest.h"
#include "storage/sharded_h5_writer.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// More segments than this means something reruns in a loop.
constexpr int kMaxSegments = 100000;

}  // namespace

std::string WorkerSegmentPath(const std::string& worker_path, int segment) {
  if (segment == 0) return worker_path;
  const fs::path p(worker_path);
  return (p.parent_path() / (p.stem().string() + ".s" + std::to_string(segment) + p.extension().string())).string();
}

WorkerSegments::WorkerSegments(const std::string& worker_path, const std::string& marker) : worker_path_(worker_path) {
  for (int k = 0; k < kMaxSegments && fs::exists(WorkerSegmentPath(worker_path, k)); ++k) {
    const std::string path = WorkerSegmentPath(worker_path, k);
    complete_.push_back(path);
    for (std::string& item : ListItems(path, marker)) items_.insert(std::move(item));
  }
}

std::string WorkerSegments::NextPath() const {
  return WorkerSegmentPath(worker_path_, static_cast<int>(complete_.size()));
}

MergeStats MergeWorkerOutputs(const std::string& output_path, int worker_count, const std::string& marker) {
  SG_CHECK(worker_count >= 1, "merge: the worker count must be >= 1, got ", worker_count);
  MergeStats stats;
  const fs::path out_dir = fs::absolute(output_path).parent_path();
  std::string signature, signature_source;
  // item -> segment file, over every worker.
  std::map<std::string, std::string> source_of;
  for (int k = 0; k < worker_count; ++k) {
    WorkerSlot slot;
    slot.index = k;
    slot.count = worker_count;
    const std::string worker_path = slot.WorkerOutputPath(output_path);
    const WorkerSegments segments(worker_path, marker);
    SG_CHECK(!segments.Complete().empty(), "merge: worker ", slot.ToString(), " has no output (", worker_path,
             "): run it, or give the worker count it ran with");
    for (const std::string& path : segments.Complete()) {
      ++stats.segments;
      SG_CHECK(fs::absolute(path).parent_path() == out_dir, "merge: ", path, " is not beside ", output_path);
      const H5File file(path, H5Mode::kReadOnly);
      const std::string s = file.ReadStringAttribute("", kOptionsSignatureAttribute);
      if (signature_source.empty()) {
        signature = s;
        signature_source = path;
      }
      SG_CHECK(s == signature, "merge: ", path, " was made with other options (", s, ") than ", signature_source, " (",
               signature, ")");
      for (const std::string& item : ListItems(path, marker)) {
        const auto [it, inserted] = source_of.emplace(item, path);
        SG_CHECK(inserted, "merge: item '", item, "' is in both ", it->second, " and ", path);
      }
    }
  }
  const std::string temp = output_path + ".tmp";
  std::unordered_set<std::string> linked;
  if (fs::exists(output_path)) {
    const H5File previous(output_path, H5Mode::kReadOnly);
    const std::string s = previous.ReadStringAttribute("", kOptionsSignatureAttribute);
    SG_CHECK(s.empty() || s == signature, "merge: ", output_path, " was merged from outputs with other options (", s,
             "), not ", signature);
    if (auto items = ReadItemManifest(output_path)) {
      linked.insert(items->begin(), items->end());
    } else {
      SG_CHECK(previous.GroupsContaining(marker).size() == previous.ExternalLinks().size(), "merge: ", output_path,
               " holds item data, not only links (a single-process output): merge into another --out");
      for (const std::string& item : previous.ExternalLinks()) linked.insert(item);
    }
    fs::copy_file(output_path, temp, fs::copy_options::overwrite_existing);  // links only: small
  } else {
    H5File create(temp, H5Mode::kCreate);
  }
  {
    H5File index(temp, H5Mode::kReadWrite);
    for (const auto& [item, path] : source_of) {
      if (linked.count(item)) continue;
      // An item may be linked already when a crash came before the manifest was written.
      if (!index.Exists(item)) index.CreateExternalLink(item, fs::path(path).filename().string(), "/" + item);
      ++stats.new_items;
    }
    if (!signature.empty()) index.WriteStringAttribute("", kOptionsSignatureAttribute, signature);
    index.Flush();
  }
  fs::rename(temp, output_path);
  std::vector<std::string> all;
  all.reserve(source_of.size() + linked.size());
  for (const auto& [item, path] : source_of) all.push_back(item);
  for (const std::string& item : linked) {
    if (!source_of.count(item)) all.push_back(item);
  }
  WriteItemManifest(output_path, all);
  stats.items = all.size();
  return stats;
}

}  // namespace sceneglue
