// `sceneglue colmap-match`: the drop-in replacement of `colmap
// exhaustive_matcher` / `sequential_matcher` / `matches_importer`: matches the
// SIFT features COLMAP already extracted into its database with SceneGlue (or
// nn), then verifies them so `colmap mapper` can run right after. Option
// names follow COLMAP's spelling.
#include "pipelines/colmap_match.h"
#include "pipelines/option_vocabulary.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include "colmap_bridge/colmap_features.h"
#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "colmap_bridge/geometric_verification.h"
#include "features/feature_cache.h"
#include "features/match_file.h"
#include "pairs/pair_file.h"
#include "pairs/pair_generation.h"
#include "pipelines/match.h"
#include "pipelines/pair_group_matching.h"
#include "pipelines/test_hooks.h"
#include "pipelines/verify.h"
#include "storage/worker_output.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"
#include "util/worker_split.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// Where cluster workers of a database put their matches.
std::string WorkerMatchesPath(const std::string& database_path) { return database_path + ".matches.h5"; }

// The features of pairs[begin, end) (clamped to the list), read on this thread.
std::vector<LoadedPair> LoadPairs(const std::vector<ImagePair>& pairs, size_t begin, size_t end, FeatureCache& cache) {
  std::vector<LoadedPair> loaded;
  for (size_t k = begin; k < std::min(end, pairs.size()); ++k) {
    loaded.push_back({pairs[k], cache.Get(pairs[k].first), cache.Get(pairs[k].second)});
  }
  return loaded;
}

// A worker: matches its share of `todo` into its own segment file, reading
// the database only (SQLite must have one writer: the merge step).
void MatchAsWorker(const ColmapMatchOptions& o, const WorkerSlot& slot, const std::vector<ImagePair>& pairs,
                   FeatureCache& cache, const PairMatcher& match_pair) {
  const std::string out = WorkerMatchesPath(o.database_path);
  const WorkerSegments segments(slot.WorkerOutputPath(out), kMatchMarker);
  std::vector<ImagePair> todo;
  for (const auto& [a, b] : pairs) {
    if (slot.Owns(OrderFreePairKey(a, b)) && !segments.Contains(PairKey(a, b))) todo.emplace_back(a, b);
  }
  if (todo.empty()) {
    std::cout << "worker " << slot.ToString() << ": every pair of its share is in " << slot.WorkerOutputPath(out)
              << "\n";
    return;
  }
  ShardedWriterOptions shard_options;
  shard_options.options_signature =
      MatchOptionsSignature(o.match) + " keypoint_score=" + std::to_string(o.keypoint_score);
  ShardedH5Writer writer(segments.NextPath(), kMatchMarker, shard_options);
  std::cout << "[1/1] worker " << slot.ToString() << " (" << slot.source << "): matching " << todo.size()
            << " pairs into " << segments.NextPath() << "\n";
  ProgressReporter progress("colmap-match", todo.size(), "pairs");
  std::vector<ImagePair> remaining;
  for (const auto& [a, b] : todo) {
    if (writer.IsDone(PairKey(a, b))) {
      progress.Advance();
    } else {
      remaining.emplace_back(a, b);
    }
  }
  const size_t group_size = PairGroupSize(o.match.parallel_pairs);
  for (size_t begin = 0; begin < remaining.size(); begin += group_size) {
    const std::vector<LoadedPair> group = LoadPairs(remaining, begin, begin + group_size, cache);
    const std::vector<PairMatches> results = MatchPairGroup(group, o.match.parallel_pairs, match_pair);
    for (size_t k = 0; k < group.size(); ++k) {
      const auto& [a, b] = group[k].names;
      WritePairMatches(writer.ShardFile(), a, b, results[k]);
      writer.Committed(PairKey(a, b));
      progress.Advance();
      MaybeAbortForTest(progress.Done());
    }
  }
  progress.Finish();
  writer.Finish();
  std::cout << "done; when every worker is done: sceneglue colmap-match --database " << o.database_path
            << " ... --merge-workers " << slot.count << "\n";
}

// The matches the workers computed for todo[begin, end) (the single writer's input).
std::vector<PairMatches> ReadWorkerMatches(H5File& worker_matches, const std::string& database_path,
                                           const std::vector<ImagePair>& todo, size_t begin, size_t end,
                                           FeatureCache& cache) {
  std::vector<PairMatches> results;
  for (size_t p = begin; p < end; ++p) {
    const auto& [a, b] = todo[p];
    auto stored = ReadPairMatches(worker_matches, a, b, cache.Get(a)->Size(), cache.Get(b)->Size());
    SG_CHECK(stored.has_value(), WorkerMatchesPath(database_path), ": no worker matched pair ", a, " ", b,
             " (rerun the workers with the same pair selection)");
    results.push_back(std::move(*stored));
  }
  return results;
}

// auto: COLMAP's verifier on 3.8 databases, ours on newer layouts (3.8's
// matches_importer would rewrite them); colmap on a newer layout is refused.
VerificationMethod ResolveVerification(VerificationMethod requested, const ColmapDatabase& database,
                                       const std::string& path) {
  const DatabaseLayout layout = database.Layout();
  VerificationMethod method = requested;
  if (method == VerificationMethod::kAuto) {
    method = LayoutIsColmap38(layout) ? VerificationMethod::kColmap : VerificationMethod::kOurs;
    if (!LayoutIsColmap38(layout)) {
      std::cout << "database layout: COLMAP " << LayoutName(layout)
                << "; the installed COLMAP's matches_importer would rewrite it in its own layout, so matches are "
                   "verified with our verifier (--verification ours)\n";
    }
  }
  SG_CHECK(method != VerificationMethod::kColmap || LayoutIsColmap38(layout), path, ": a COLMAP ", LayoutName(layout),
           " database cannot be verified by COLMAP 3.8's matches_importer (it would rewrite the file in the 3.8 "
           "layout); use --verification ours");
  return method;
}

// The database's images by name (COLMAP orders sequential matching by name) and cameras by id.
struct DatabaseContents {
  std::map<std::string, DatabaseImage> images;
  std::map<uint32_t, Camera> cameras;
  std::vector<std::string> names;
};

DatabaseContents ReadContents(ColmapDatabase& database, const std::string& path) {
  DatabaseContents c;
  for (const DatabaseImage& image : database.ReadImages()) c.images[image.name] = image;
  for (const Camera& camera : database.ReadCameras()) c.cameras[camera.camera_id] = camera;
  SG_CHECK(!c.images.empty(), path, ": no images");
  for (const auto& [name, image] : c.images) c.names.push_back(name);
  return c;
}

// exhaustive / sequential from pairs/pair_generation.h, or the match list (its names checked).
std::vector<ImagePair> SelectPairs(const ColmapMatchOptions& o, const DatabaseContents& c) {
  if (o.exhaustive) return ExhaustivePairs(c.names);
  if (o.sequential) {
    SequentialPairsOptions s;
    s.overlap = o.overlap;
    s.quadratic_overlap = o.quadratic_overlap;
    return SequentialPairs(c.names, s);
  }
  std::vector<ImagePair> pairs = CleanPairs(ReadPairsFile(o.match_list), nullptr);
  for (const auto& [a, b] : pairs) {
    for (const std::string* n : {&a, &b}) {
      SG_CHECK(c.images.count(*n), o.match_list, ": pair ", a, " ", b, " names ", *n, ", which is not in ",
               o.database_path);
    }
  }
  return pairs;
}

// One pair's matches as database rows; a re-matched pair loses its stale geometry. Returns the rows.
size_t WritePair(ColmapDatabase& database, const DatabaseContents& c, const ImagePair& pair, const PairMatches& matches,
                 bool overwrite) {
  std::vector<FeatureMatch> rows;
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    if (matches.matches0[i] >= 0)
      rows.emplace_back(static_cast<uint32_t>(i), static_cast<uint32_t>(matches.matches0[i]));
  }
  const uint32_t id0 = c.images.at(pair.first).image_id, id1 = c.images.at(pair.second).image_id;
  database.WriteMatches(id0, id1, rows, overwrite);
  if (overwrite) database.DeleteTwoViewGeometry(id0, id1);  // stale: re-verified below
  return rows.size();
}

// The pairs' matches into the database, `batch_size` pairs per transaction (a
// kill leaves whole batches); from the workers' merged files with merge_workers.
size_t WriteMatches(const ColmapMatchOptions& o, ColmapDatabase& database, const DatabaseContents& c,
                    const std::vector<ImagePair>& todo, FeatureCache& cache, const PairMatcher& match_pair) {
  std::unique_ptr<H5File> worker_matches;
  if (o.merge_workers > 0) {
    const MergeStats merged = MergeWorkerOutputs(WorkerMatchesPath(o.database_path), o.merge_workers, kMatchMarker);
    std::cout << "    merged " << merged.segments << " worker files: " << merged.items << " pairs\n";
    worker_matches = std::make_unique<H5File>(WorkerMatchesPath(o.database_path), H5Mode::kReadOnly);
  }
  ProgressReporter progress("colmap-match", todo.size(), "pairs");
  size_t total_matches = 0;
  const size_t group_size = PairGroupSize(o.match.parallel_pairs);
  for (size_t begin = 0; begin < todo.size(); begin += o.batch_size) {
    ColmapDatabase::Transaction transaction(database);
    const size_t batch_end = std::min(todo.size(), begin + o.batch_size);
    for (size_t group_begin = begin; group_begin < batch_end; group_begin += group_size) {
      const size_t group_end = std::min(batch_end, group_begin + group_size);
      const std::vector<PairMatches> results =
          worker_matches
              ? ReadWorkerMatches(*worker_matches, o.database_path, todo, group_begin, group_end, cache)
              : MatchPairGroup(LoadPairs(todo, group_begin, group_end, cache), o.match.parallel_pairs, match_pair);
      for (size_t p = group_begin; p < group_end; ++p) {
        total_matches += WritePair(database, c, todo[p], results[p - group_begin], o.overwrite);
        progress.Advance();
      }
    }
    transaction.Commit();
    MaybeAbortForTest(progress.Done());
  }
  progress.Finish();
  std::cout << "    " << total_matches << " matches written to " << o.database_path << "\n";
  return total_matches;
}

// The first verification of every pair; returns how many pairs have enough inliers.
size_t VerifyPairs(const ColmapMatchOptions& o, VerificationMethod method, ColmapDatabase& database,
                   const DatabaseContents& c, const std::vector<ImagePair>& pairs, const ColmapRunner* colmap) {
  if (method == VerificationMethod::kColmap) {
    const std::string list = o.database_path + ".sceneglue_pairs.txt";
    WritePairsFile(list, pairs);
    colmap->VerifyMatches(o.database_path, list, ColmapVerificationOptions{});
    fs::remove(list);
  } else {
    VerifyMatchesRobust(database, pairs, RobustVerificationOptions{});
  }
  size_t verified = 0;
  for (const auto& [a, b] : pairs) {
    const auto g = database.ReadTwoViewGeometry(c.images.at(a).image_id, c.images.at(b).image_id);
    verified += g && g->inlier_matches.size() >= static_cast<size_t>(ColmapVerificationOptions{}.min_num_inliers);
  }
  return verified;
}

// Refinement across the verified tracks; returns the database the mapper reads.
std::string RefineKeypoints(ColmapMatchOptions o, int num_stages) {
  o.refinement.database_path = o.database_path;
  std::cout << "[3/" << num_stages << "] keypoint refinement across the verified tracks -> "
            << o.refinement.ResolvedOutputPath() << "\n";
  const ColmapRefineSummary r = RefineDatabaseKeypoints(o.refinement);
  std::cout << std::fixed << std::setprecision(3) << "    " << r.refinement.num_moved << " of "
            << r.refinement.num_observations << " observations moved (median " << r.refinement.median_shift_px
            << " px, p95 " << r.refinement.p95_shift_px << " px) over " << r.tracks.num_tracks << " tracks in "
            << std::setprecision(1) << r.seconds << " s"
            << (o.refinement.in_place ? "; the extracted keypoints are kept (--restore-keypoints)" : "") << "\n";
  return r.database_path;
}

// The refined database's matches verified again at the refined precision; returns the pairs verified.
size_t Reverify(const ColmapMatchOptions& o, VerificationMethod method, const std::string& map_database,
                const std::vector<ImagePair>& pairs, const ColmapRunner* colmap) {
  std::cout << "[4/4] geometric verification (" << NameOf(method) << ") again on the refined keypoints at "
            << o.refined_max_error << " px\n";
  const std::string list = map_database + ".sceneglue_pairs.txt";
  WritePairsFile(list, pairs);
  VerifyOptions v;
  v.database = map_database;
  v.pairs_file = list;
  v.method = method;
  v.thresholds.max_error = o.refined_max_error;
  v.thresholds.max_num_trials = std::min(v.thresholds.max_num_trials, kRefinedMaxNumTrials);
  v.replace_existing = true;
  v.keep_previous_below_share = kRefinedKeepFirstBelowShare;
  const VerifySummary s = RunVerify(v, colmap);
  fs::remove(list);
  std::cout << "    " << s.inliers << " inlier matches (" << s.kept_previous
            << " pairs kept their first geometry: the new one had less than half its inliers)\n";
  return s.verified;
}

}  // namespace

void ColmapMatchOptions::Check() const {
  SG_CHECK(!database_path.empty(), "colmap-match: --database (--database_path) is required");
  SG_CHECK(exhaustive + sequential + !match_list.empty() == 1,
           "colmap-match: give exactly one of --exhaustive, --sequential, --match-list");
  SG_CHECK(verification == VerificationMethod::kAuto || verification == VerificationMethod::kColmap ||
               verification == VerificationMethod::kOurs,
           "colmap-match: --verification must be auto, colmap or ours, got ", NameOf(verification));
  SG_CHECK(overlap >= 1 && batch_size >= 1, "colmap-match: --num-matched (--overlap) and --batch-size must be >= 1");
  SG_CHECK(keypoint_score > 0 && keypoint_score <= 1, "colmap-match: --keypoint-score must be in (0, 1]");
  SG_CHECK(merge_workers >= 0, "colmap-match: --merge-workers must be >= 0");
  SG_CHECK(match.parallel_pairs >= 1 && match.parallel_pairs <= kMaxParallelPairs,
           "colmap-match: --parallel-pairs must be in [1, ", kMaxParallelPairs, "], got ", match.parallel_pairs);
  SG_CHECK(!refine || !refinement.image_path.empty(), "colmap-match: --refine needs --images (--image_path)");
  SG_CHECK(!refine || worker.empty(), "colmap-match: --refine runs with the single writer, not a --worker");
  SG_CHECK(!(refine && restore_keypoints), "colmap-match: give --refine or --restore-keypoints, not both");
  if (refine) refinement.refinement.Check();
  SG_CHECK(refined_max_error >= 0, "colmap-match: --refined-max-error must be >= 0 (0: off), got ", refined_max_error);
}

ColmapMatchSummary RunColmapMatch(const ColmapMatchOptions& o) {
  o.Check();
  if (o.restore_keypoints) {
    const size_t restored = RestoreDatabaseKeypoints(o.database_path);
    std::cout << (restored ? "restored the extracted keypoints of " + std::to_string(restored) + " images in "
                           : "no refined keypoints to restore in ")
              << o.database_path << "\n";
    return {};
  }
  const bool reverify = o.refine && o.refined_max_error > 0;
  const int num_stages = 2 + (o.refine ? 1 : 0) + (reverify ? 1 : 0);
  SG_CHECK(fs::exists(o.database_path), o.database_path, ": no such database (run colmap feature_extractor first)");
  ColmapDatabase database(o.database_path);
  const VerificationMethod verification = ResolveVerification(o.verification, database, o.database_path);
  CheckDatabaseIsMatchable(database);
  std::unique_ptr<ColmapRunner> colmap;
  if (verification == VerificationMethod::kColmap) {
    ColmapRunnerOptions runner_options;
    runner_options.binary = o.colmap;
    runner_options.log_path = o.database_path + ".colmap.log";
    colmap = std::make_unique<ColmapRunner>(runner_options);
  }
  const DatabaseContents contents = ReadContents(database, o.database_path);
  const std::vector<ImagePair> pairs = SelectPairs(o, contents);
  std::vector<ImagePair> todo;
  for (const auto& [a, b] : pairs) {
    if (o.overwrite || !database.ReadMatches(contents.images.at(a).image_id, contents.images.at(b).image_id)) {
      todo.emplace_back(a, b);
    }
  }
  std::cout << "[1/" << num_stages << "] matching " << todo.size() << " of " << pairs.size() << " pairs with "
            << NameOf(o.match.matcher) << " (" << pairs.size() - todo.size() << " already matched)\n";
  const PairMatcher match_pair = MakePairMatcher(o.match);
  DatabaseFeatureOptions feature_options;
  feature_options.keypoint_score = o.keypoint_score;
  FeatureCache cache(
      [&](const std::string& name) {
        const DatabaseImage& image = contents.images.at(name);
        return ReadDatabaseFeatures(database, image.image_id, contents.cameras.at(image.camera_id), feature_options);
      },
      o.match.cache_images);
  const WorkerSlot slot = ParseWorkerSlot(o.worker);
  SG_CHECK(!(slot.IsSplit() && o.merge_workers > 0), "colmap-match: give --worker or --merge-workers, not both");
  if (slot.IsSplit()) {
    MatchAsWorker(o, slot, todo, cache, match_pair);
    return {pairs.size(), todo.size(), 0, 0};
  }
  const size_t total_matches = WriteMatches(o, database, contents, todo, cache, match_pair);
  std::cout << "[2/" << num_stages << "] geometric verification (" << NameOf(verification) << ")\n";
  size_t verified = VerifyPairs(o, verification, database, contents, pairs, colmap.get());
  const std::string map_database = o.refine ? RefineKeypoints(o, num_stages) : o.database_path;
  if (reverify) verified = Reverify(o, verification, map_database, pairs, colmap.get());
  std::cout << "done: " << verified << " of " << pairs.size()
            << " pairs verified; now run colmap mapper --database_path " << map_database
            << " --image_path IMAGES --output_path SPARSE\n";
  ColmapMatchSummary summary{pairs.size(), todo.size(), total_matches, verified};
  summary.refined_database = o.refine ? map_database : "";
  return summary;
}

}  // namespace sceneglue
