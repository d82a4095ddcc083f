// Outputs of cluster workers and their merge (the design is in
// docs/ARCHITECTURE.md, "Scale-out"):
//  - a worker's output is a list of immutable, complete-or-absent segments:
//    `matches.w2of4.h5`, then `matches.w2of4.s1.h5`, ... A rerun (more pairs,
//    or after a kill) writes only the items no segment holds into the next
//    segment, so finished files are never rewritten;
//  - `MergeWorkerOutputs` makes one index file of external links to every
//    item of every segment: no item data is copied, and merging again copies
//    the previous index (links only) and adds the new items' links. Readers
//    see one ordinary features/matches file.
#pragma once

#include <string>
#include <unordered_set>
#include <vector>

#include "util/worker_split.h"

namespace sceneglue {

class WorkerSegments {
 public:
  // `worker_path`: WorkerSlot::WorkerOutputPath of the output.
  WorkerSegments(const std::string& worker_path, const std::string& marker);
  const std::vector<std::string>& Complete() const { return complete_; }
  bool Contains(const std::string& item) const { return items_.count(item) > 0; }
  size_t NumItems() const { return items_.size(); }
  // Where new items go: the first segment that does not exist yet (shards of
  // a killed run into it are resumed by ShardedH5Writer).
  std::string NextPath() const;

 private:
  std::string worker_path_;
  std::vector<std::string> complete_;
  std::unordered_set<std::string> items_;
};

// Segment k of a worker output (0: the path itself).
std::string WorkerSegmentPath(const std::string& worker_path, int segment);

struct MergeStats {
  size_t segments = 0;
  size_t items = 0;      // in the merged index
  size_t new_items = 0;  // linked by this merge
};

// Links every item of the segments of workers 0..count-1 of `output_path`
// into `output_path` (replaced atomically; a previous index keeps its links).
// Throws Error naming the files when a worker has no output, an item is in
// two files, or the segments' options signatures differ.
MergeStats MergeWorkerOutputs(const std::string& output_path, int worker_count, const std::string& marker);

}  // namespace sceneglue
