// `sceneglue colmap-match`: the drop-in replacement of `colmap
// exhaustive_matcher` / `sequential_matcher` / `matches_importer`: matches the
// SIFT features COLMAP already extracted into its database with SceneGlue (or
// nn), then verifies them so `colmap mapper` can run right after. Option
// names follow COLMAP's spelling.
#include "pipelines/colmap_match.h"
#include "pipelines/option_vocabulary.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <iomanip>
#include <memory>
#include "pipelines/match.h"
#include "pipelines/pair_group_matching.h"
#include "colmap_bridge/colmap_features.h"
#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "colmap_bridge/geometric_verification.h"
#include "pipelines/verify.h"
#include "features/feature_cache.h"
#include "pairs/pair_file.h"
#include "pairs/pair_generation.h"
#include "pipelines/test_hooks.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"
#include "util/worker_split.h"
#include "features/match_file.h"
#include "storage/worker_output.h"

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
    std::cout << "worker " << slot.ToString() << ": every pair of its share is in " << slot.WorkerOutputPath(out) << "\n";
    return;
  }
  ShardedWriterOptions shard_options;
  shard_options.options_signature = MatchOptionsSignature(o.match) + " keypoint_score=" + std::to_string(o.keypoint_score);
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
  std::cout << "done; when every worker is done: sceneglue colmap-match --database_path " << o.database_path
            << " ... --merge_workers " << slot.count << "\n";
}

}  // namespace

void ColmapMatchOptions::Check() const {
  SG_CHECK(!database_path.empty(), "colmap-match: --database_path is required");
  SG_CHECK(exhaustive + sequential + !match_list.empty() == 1,
           "colmap-match: give exactly one of --exhaustive, --sequential, --match_list");
  SG_CHECK(verification == VerificationMethod::kAuto || verification == VerificationMethod::kColmap ||
               verification == VerificationMethod::kOurs,
           "colmap-match: --verification must be auto, colmap or ours, got ", NameOf(verification));
  SG_CHECK(overlap >= 1 && batch_size >= 1, "colmap-match: --overlap and --batch_size must be >= 1");
  SG_CHECK(keypoint_score > 0 && keypoint_score <= 1, "colmap-match: --keypoint_score must be in (0, 1]");
  SG_CHECK(merge_workers >= 0, "colmap-match: --merge_workers must be >= 0");
  SG_CHECK(match.parallel_pairs >= 1 && match.parallel_pairs <= kMaxParallelPairs,
           "colmap-match: --parallel-pairs must be in [1, ", kMaxParallelPairs, "], got ", match.parallel_pairs);
  SG_CHECK(!refine || !refinement.image_path.empty(), "colmap-match: --refine needs --image_path");
  SG_CHECK(!refine || worker.empty(), "colmap-match: --refine runs with the single writer, not a --worker");
  SG_CHECK(!(refine && restore_keypoints), "colmap-match: give --refine or --restore_keypoints, not both");
  if (refine) refinement.refinement.Check();
  SG_CHECK(refined_max_error >= 0, "colmap-match: --refined_max_error must be >= 0 (0: off), got ", refined_max_error);
}

ColmapMatchSummary RunColmapMatch(ColmapMatchOptions o) {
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
  const DatabaseLayout layout = database.Layout();
  if (o.verification == VerificationMethod::kAuto) {
    o.verification = LayoutIsColmap38(layout) ? VerificationMethod::kColmap : VerificationMethod::kOurs;
    if (!LayoutIsColmap38(layout)) {
      std::cout << "database layout: COLMAP " << LayoutName(layout)
                << "; the installed COLMAP's matches_importer would rewrite it in its own layout, so matches are "
                   "verified with our verifier (--verification ours)\n";
    }
  }
  SG_CHECK(o.verification != VerificationMethod::kColmap || LayoutIsColmap38(layout), o.database_path, ": a COLMAP ", LayoutName(layout),
           " database cannot be verified by COLMAP 3.8's matches_importer (it would rewrite the file in the 3.8 "
           "layout); use --verification ours");
  CheckDatabaseIsMatchable(database);
  std::unique_ptr<ColmapRunner> colmap;
  if (o.verification == VerificationMethod::kColmap) {
    ColmapRunnerOptions runner_options;
    runner_options.binary = o.colmap;
    runner_options.log_path = o.database_path + ".colmap.log";
    colmap = std::make_unique<ColmapRunner>(runner_options);
  }
  std::map<std::string, DatabaseImage> images;
  std::map<uint32_t, Camera> cameras;
  for (const DatabaseImage& image : database.ReadImages()) images[image.name] = image;
  for (const Camera& camera : database.ReadCameras()) cameras[camera.camera_id] = camera;
  SG_CHECK(!images.empty(), o.database_path, ": no images");
  std::vector<std::string> names;  // COLMAP orders sequential matching by image name
  for (const auto& [name, image] : images) names.push_back(name);

  std::vector<ImagePair> pairs;
  if (o.exhaustive) {
    pairs = ExhaustivePairs(names);
  } else if (o.sequential) {
    SequentialPairsOptions s;
    s.overlap = o.overlap;
    s.quadratic_overlap = o.quadratic_overlap;
    pairs = SequentialPairs(names, s);
  } else {
    pairs = CleanPairs(ReadPairsFile(o.match_list), nullptr);
    for (const auto& [a, b] : pairs) {
      for (const std::string* n : {&a, &b}) {
        SG_CHECK(images.count(*n), o.match_list, ": pair ", a, " ", b, " names ", *n, ", which is not in ", o.database_path);
      }
    }
  }
  std::vector<ImagePair> todo;
  for (const auto& pair : pairs) {
    if (o.overwrite || !database.ReadMatches(images[pair.first].image_id, images[pair.second].image_id)) {
      todo.push_back(pair);
    }
  }
  std::cout << "[1/" << num_stages << "] matching " << todo.size() << " of " << pairs.size() << " pairs with " << NameOf(o.match.matcher) << " ("
            << pairs.size() - todo.size() << " already matched)\n";
  const PairMatcher match_pair = MakePairMatcher(o.match);
  DatabaseFeatureOptions feature_options;
  feature_options.keypoint_score = o.keypoint_score;
  FeatureCache cache(
      [&](const std::string& name) {
        const DatabaseImage& image = images.at(name);
        return ReadDatabaseFeatures(database, image.image_id, cameras.at(image.camera_id), feature_options);
      },
      o.match.cache_images);
  const WorkerSlot slot = ParseWorkerSlot(o.worker);
  SG_CHECK(!(slot.IsSplit() && o.merge_workers > 0), "colmap-match: give --worker or --merge_workers, not both");
  if (slot.IsSplit()) {
    MatchAsWorker(o, slot, todo, cache, match_pair);
    return {pairs.size(), todo.size(), 0, 0};
  }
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
    // One transaction per batch: a kill at any moment leaves whole batches, and a database COLMAP opens.
    ColmapDatabase::Transaction transaction(database);
    const size_t batch_end = std::min(todo.size(), begin + o.batch_size);
    for (size_t group_begin = begin; group_begin < batch_end; group_begin += group_size) {
      const size_t group_end = std::min(batch_end, group_begin + group_size);
      std::vector<PairMatches> results;
      if (worker_matches) {
        // The single writer: matches the workers computed.
        for (size_t p = group_begin; p < group_end; ++p) {
          const auto& [a, b] = todo[p];
          auto stored = ReadPairMatches(*worker_matches, a, b, cache.Get(a)->Size(), cache.Get(b)->Size());
          SG_CHECK(stored.has_value(), WorkerMatchesPath(o.database_path), ": no worker matched pair ", a, " ", b,
                   " (rerun the workers with the same pair selection)");
          results.push_back(std::move(*stored));
        }
      } else {
        results = MatchPairGroup(LoadPairs(todo, group_begin, group_end, cache), o.match.parallel_pairs, match_pair);
      }
      for (size_t p = group_begin; p < group_end; ++p) {
        const auto& [a, b] = todo[p];
        const PairMatches& matches = results[p - group_begin];
        std::vector<FeatureMatch> rows;
        for (size_t i = 0; i < matches.matches0.size(); ++i) {
          if (matches.matches0[i] >= 0) rows.emplace_back(static_cast<uint32_t>(i), static_cast<uint32_t>(matches.matches0[i]));
        }
        const uint32_t id0 = images[a].image_id, id1 = images[b].image_id;
        database.WriteMatches(id0, id1, rows, /*overwrite=*/o.overwrite);
        if (o.overwrite) database.DeleteTwoViewGeometry(id0, id1);  // stale: re-verified below
        total_matches += rows.size();
        progress.Advance();
      }
    }
    transaction.Commit();
    MaybeAbortForTest(progress.Done());
  }
  progress.Finish();
  std::cout << "    " << total_matches << " matches written to " << o.database_path << "\n";
  std::cout << "[2/" << num_stages << "] geometric verification (" << NameOf(o.verification) << ")\n";
  if (o.verification == VerificationMethod::kColmap) {
    const std::string list = o.database_path + ".sceneglue_pairs.txt";
    WritePairsFile(list, pairs);
    colmap->VerifyMatches(o.database_path, list, ColmapVerificationOptions{});
    fs::remove(list);
  } else {
    VerifyMatchesRobust(database, pairs, RobustVerificationOptions{});
  }
  size_t verified = 0;
  for (const auto& [a, b] : pairs) {
    const auto g = database.ReadTwoViewGeometry(images[a].image_id, images[b].image_id);
    verified += g && g->inlier_matches.size() >= static_cast<size_t>(ColmapVerificationOptions{}.min_num_inliers);
  }
  std::string map_database = o.database_path;
  if (o.refine) {
    o.refinement.database_path = o.database_path;
    std::cout << "[3/" << num_stages << "] keypoint refinement across the verified tracks -> "
              << o.refinement.ResolvedOutputPath() << "\n";
    const ColmapRefineSummary r = RefineDatabaseKeypoints(o.refinement);
    std::cout << std::fixed << std::setprecision(3) << "    " << r.refinement.num_moved << " of "
              << r.refinement.num_observations << " observations moved (median " << r.refinement.median_shift_px
              << " px, p95 " << r.refinement.p95_shift_px << " px) over " << r.tracks.num_tracks << " tracks in "
              << std::setprecision(1) << r.seconds << " s"
              << (o.refinement.in_place ? "; the extracted keypoints are kept (--restore_keypoints)" : "") << "\n";
    map_database = r.database_path;
  }
  if (reverify) {
    std::cout << "[4/4] geometric verification (" << NameOf(o.verification) << ") again on the refined keypoints at "
              << o.refined_max_error << " px\n";
    const std::string list = map_database + ".sceneglue_pairs.txt";
    WritePairsFile(list, pairs);
    VerifyOptions v;
    v.database = map_database;
    v.pairs_file = list;
    v.method = o.verification;
    v.thresholds.max_error = o.refined_max_error;
    v.thresholds.max_num_trials = std::min(v.thresholds.max_num_trials, kRefinedMaxNumTrials);
    v.replace_existing = true;
    v.keep_previous_below_share = kRefinedKeepFirstBelowShare;
    const VerifySummary s = RunVerify(v, colmap.get());
    fs::remove(list);
    verified = s.verified;
    std::cout << "    " << s.inliers << " inlier matches (" << s.kept_previous
              << " pairs kept their first geometry: the new one had less than half its inliers)\n";
  }
  std::cout << "done: " << verified << " of " << pairs.size() << " pairs verified; now run colmap mapper --database_path "
            << map_database << " --image_path IMAGES --output_path SPARSE\n";
  ColmapMatchSummary summary{pairs.size(), todo.size(), total_matches, verified};
  summary.refined_database = o.refine ? map_database : "";
  return summary;
}


}  // namespace sceneglue
