#include "storage/sharded_h5_writer.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "storage/item_manifest.h"
#include "util/error.h"

namespace sceneglue {
namespace fs = std::filesystem;
namespace {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr const char* kShardPrefix = "shard-";
constexpr const char* kShardSuffix = ".h5";

std::vector<fs::path> CompleteShards(const std::string& dir) {
  std::vector<fs::path> shards;
  if (!fs::is_directory(dir)) return shards;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kShardPrefix, 0) == 0 && entry.path().extension() == kShardSuffix) shards.push_back(entry.path());
  }
  std::sort(shards.begin(), shards.end());
  return shards;
}

}  // namespace

void ShardedWriterOptions::Check() const {
  SG_CHECK(items_per_shard > 0, "sharded writer: items_per_shard must be > 0");
  SG_CHECK(seconds_per_shard > 0, "sharded writer: seconds_per_shard must be > 0");
}

ShardedH5Writer::ShardedH5Writer(const std::string& output_path, const std::string& marker,
                                 const ShardedWriterOptions& options)
    : output_path_(output_path), marker_(marker), options_(options), parts_dir_(output_path + ".parts") {
  options_.Check();
  const fs::path parent = fs::absolute(output_path).parent_path();
  SG_CHECK(fs::is_directory(parent), output_path, ": the output folder ", parent.string(), " does not exist");
  const std::string lock_path = output_path + ".lock";
  lock_fd_ = ::open(lock_path.c_str(), O_CREAT | O_RDWR, 0644);
  SG_CHECK(lock_fd_ >= 0, lock_path, ": cannot create the lock file");
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    SG_THROW(output_path, ": another process is writing this file (", lock_path, " is locked)");
  }
  if (fs::exists(output_path)) {
    const H5File existing(output_path, H5Mode::kReadOnly);
    const std::string stored = existing.ReadStringAttribute("", kOptionsSignatureAttribute);
    if (!options_.options_signature.empty() && !stored.empty() && stored != options_.options_signature) {
      ::close(lock_fd_);
      lock_fd_ = -1;
      SG_THROW(output_path, ": was written with other options (", stored, "), not these (", options_.options_signature,
               "); its items would be kept as they are: write to another --out or delete it");
    }
    for (const std::string& item : ListItems(output_path, marker_)) done_.insert(item);
  }
  fs::create_directories(parts_dir_);
  for (const fs::path& shard : CompleteShards(parts_dir_)) {
    const H5File file(shard.string(), H5Mode::kReadOnly);
    for (const std::string& item : file.GroupsContaining(marker_)) done_.insert(item);
    const std::string stem = shard.stem().string().substr(std::string(kShardPrefix).size());
    next_shard_ = std::max(next_shard_, std::stoi(stem) + 1);
  }
  // Leftovers of a killed run (unfinished shards or merges) are discarded.
  for (const auto& entry : fs::directory_iterator(parts_dir_)) {
    if (entry.path().extension() != kShardSuffix) fs::remove(entry.path());
  }
  fs::remove(output_path_ + ".tmp");
}

ShardedH5Writer::~ShardedH5Writer() {
  try {
    CommitShard();
  } catch (...) {
    // Destructors must not throw; the shard stays uncommitted and is redone.
  }
  // A run that failed before its first item leaves nothing behind.
  std::error_code ignored;
  if (fs::is_empty(parts_dir_, ignored)) fs::remove(parts_dir_, ignored);
  if (lock_fd_ >= 0) {
    // Unlink while still holding the lock, so no other writer can be inside.
    ::unlink((output_path_ + ".lock").c_str());
    ::close(lock_fd_);
  }
}

H5File& ShardedH5Writer::ShardFile() {
  if (!shard_) {
    char name[32];
    std::snprintf(name, sizeof(name), "%s%06d%s", kShardPrefix, next_shard_++, kShardSuffix);
    shard_final_path_ = parts_dir_ + "/" + name;
    shard_temp_path_ = shard_final_path_ + ".partial";
    shard_ = std::make_unique<H5File>(shard_temp_path_, H5Mode::kCreate);
    shard_items_ = 0;
    shard_started_ = NowSeconds();
  }
  return *shard_;
}

void ShardedH5Writer::Committed(const std::string& item) {
  done_.insert(item);
  ++shard_items_;
  if (shard_items_ >= options_.items_per_shard || NowSeconds() - shard_started_ >= options_.seconds_per_shard) {
    CommitShard();
  }
}

void ShardedH5Writer::CommitShard() {
  if (!shard_) return;
  try {
    shard_->Flush();
  } catch (...) {
    // A full disk: drop the unfinished shard (its items are redone next run).
    shard_.reset();
    std::error_code ignored;
    fs::remove(shard_temp_path_, ignored);
    throw;
  }
  shard_.reset();  // closes the file
  if (shard_items_ == 0) {
    fs::remove(shard_temp_path_);
    return;
  }
  fs::rename(shard_temp_path_, shard_final_path_);
}

size_t ShardedH5Writer::Finish() {
  CommitShard();
  const std::vector<fs::path> shards = CompleteShards(parts_dir_);
  if (shards.empty() && fs::exists(output_path_)) {
    fs::remove_all(parts_dir_);
    return done_.size();
  }
  const std::string temp = output_path_ + ".tmp";
  if (fs::exists(output_path_)) {
    fs::copy_file(output_path_, temp, fs::copy_options::overwrite_existing);
  } else {
    H5File create(temp, H5Mode::kCreate);
  }
  size_t items = 0;
  try {
    H5File merged(temp, H5Mode::kReadWrite);
    const std::vector<std::string> present = merged.GroupsContaining(marker_);
    std::set<std::string> have(present.begin(), present.end());
    for (const fs::path& shard : shards) {
      const H5File part(shard.string(), H5Mode::kReadOnly);
      for (const std::string& item : part.GroupsContaining(marker_)) {
        if (have.insert(item).second) merged.CopyFrom(part, item);
      }
    }
    if (!options_.options_signature.empty()) {
      merged.WriteStringAttribute("", kOptionsSignatureAttribute, options_.options_signature);
    }
    merged.Flush();
    items = have.size();
  } catch (...) {
    // The output stays as it was and the shards stay for the next run.
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
  fs::rename(temp, output_path_);
  WriteItemManifest(output_path_, std::vector<std::string>(done_.begin(), done_.end()));
  fs::remove_all(parts_dir_);
  return items;
}

}  // namespace sceneglue
