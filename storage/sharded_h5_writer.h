// Crash-safe writing of item-per-group HDF5 files (features.h5, matches.h5).
//
// Design: the output file is only ever replaced whole, by rename. While a run
// works, finished items go into shard files in `<out>.parts/`, each written
// under a temporary name and renamed when complete, so a shard is either
// absent or whole. `Finish()` copies the output (if any) plus every shard into
// `<out>.tmp`, renames it over the output, then deletes the shards. A kill at
// any moment therefore leaves the output as it was (an openable file), plus
// complete shards that the next run counts as done and merges. A lock file
// refuses a second concurrent writer of the same output.

constexpr const char* kOptionsSignatureAttribute = "sceneglue_options";
#pragma once

#include <memory>
#include <set>
#include <string>

#include "storage/h5_file.h"

namespace sceneglue {

struct ShardedWriterOptions {
  size_t items_per_shard = 64;    // a shard is committed after this many items ...
  double seconds_per_shard = 30;  // ... or after this long, whichever comes first
  // What made the items (e.g. the matcher and its options), stored as the
  // output's root attribute `sceneglue_options`. Resuming into an output made
  // with other options is refused with both signatures; outputs without the
  // attribute (older files) are accepted. Empty: not checked.
  std::string options_signature;

  void Check() const;
};

class ShardedH5Writer {
 public:
  // `marker`: the dataset whose presence marks a complete item in a group
  // (e.g. "keypoints" for features, "matches0" for matches).
  ShardedH5Writer(const std::string& output_path, const std::string& marker, const ShardedWriterOptions& options);
  ~ShardedH5Writer();  // commits the open shard; does not merge (call Finish)

  // Items already in the output or in complete shards.
  bool IsDone(const std::string& item) const { return done_.count(item) > 0; }
  size_t NumDone() const { return done_.size(); }

  // The file to write the next item into (the open shard). Call Committed(item)
  // after writing it completely.
  H5File& ShardFile();
  void Committed(const std::string& item);

  // Commits the open shard, merges everything into the output atomically and
  // removes the shards. Returns the number of items in the output.
  size_t Finish();

  const std::string& OutputPath() const { return output_path_; }

 private:
  void CommitShard();
  std::string output_path_;
  std::string marker_;
  ShardedWriterOptions options_;
  std::string parts_dir_;
  int lock_fd_ = -1;
  std::set<std::string> done_;
  std::unique_ptr<H5File> shard_;
  std::string shard_temp_path_, shard_final_path_;
  size_t shard_items_ = 0;
  double shard_started_ = 0;
  int next_shard_ = 0;
};

}  // namespace sceneglue
