// `sceneglue match`: match the pairs of an HLoc pair file with SceneGlue or
// nearest neighbours into an HLoc-layout matches.h5, resumable and crash-safe.
#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "features/feature_cache.h"
#include "features/feature_file.h"
#include "features/keypoint_budget.h"
#include "features/match_file.h"
#include "matcher/candidate_keypoints.h"
#include "matcher/default_weights.h"
#include "matcher/inference_engine.h"
#include "matcher/nn_matcher.h"
#include "matcher/sceneglue_matcher.h"
#include "matcher/visibility_pruning.h"
#include "pairs/pair_file.h"
#include "pipelines/match.h"
#include "pipelines/option_vocabulary.h"
#include "pipelines/pair_group_matching.h"
#include "pipelines/test_hooks.h"
#include "storage/item_manifest.h"
#include "storage/sharded_h5_writer.h"
#include "storage/worker_output.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"
#include "util/sha256.h"
#include "util/thread_count.h"

namespace sceneglue {
namespace {

constexpr size_t kMissingNamesShown = 5;

// Checks that every name of the pairs is in its features file; one error
// lists the count and the first few missing names.
void CheckNames(const std::vector<ImagePair>& pairs, const FeatureFileReader& query,
                const FeatureFileReader& reference) {
  // One listing per file (its manifest when there is one), not a lookup per pair.
  const std::vector<std::string> query_list = ListItems(query.Path(), kFeatureMarker);
  const std::unordered_set<std::string> query_names(query_list.begin(), query_list.end());
  std::unordered_set<std::string> reference_names;
  if (reference.Path() != query.Path()) {
    const std::vector<std::string> list = ListItems(reference.Path(), kFeatureMarker);
    reference_names.insert(list.begin(), list.end());
  }
  const auto& ref_names = reference.Path() != query.Path() ? reference_names : query_names;
  std::set<std::string> missing;
  for (const auto& [a, b] : pairs) {
    if (!query_names.count(a)) missing.insert(a + " (" + query.Path() + ")");
    if (!ref_names.count(b)) missing.insert(b + " (" + reference.Path() + ")");
  }
  if (missing.empty()) return;
  std::string first;
  size_t shown = 0;
  for (const std::string& name : missing) {
    if (shown++ == kMissingNamesShown) break;
    first += (first.empty() ? "" : ", ") + name;
  }
  SG_THROW(missing.size(), " image names of the pairs are missing from the features: ", first,
           missing.size() > kMissingNamesShown ? ", ..." : "");
}

}  // namespace

namespace {

// The matcher applied to the keypoints a budget keeps (each image's strongest,
// or the pair's candidates), with the matches mapped back to the full images'
// indices.
PairMatcher WithKeypointBudget(PairMatcher match_pair, const MatchOptions& o) {
  const bool candidates = o.keypoint_selection == KeypointSelection::kCandidates;
  if (candidates && o.matcher != MatcherKind::kSceneGlue) return match_pair;
  if (o.keypoint_budget == 0 && !(candidates && o.candidate_min_similarity > 0)) return match_pair;
  if (candidates) {
    CandidateSelectionOptions selection;
    selection.budget = o.keypoint_budget;
    selection.min_similarity = o.candidate_min_similarity;
    selection.bf16 = o.precision != PrecisionChoice::kFloat32;
    selection.nn_ratio = o.candidate_nn_ratio;
    selection.Check();
    return [match_pair = std::move(match_pair), selection](const ImageFeatures& a, const ImageFeatures& b) {
      const CandidateSelection kept = SelectCandidateKeypoints(a, b, selection);
      if (kept.kept0.IsAll() && kept.kept1.IsAll()) return match_pair(a, b);
      PairMatches matches = ExpandSubsetMatches(
          match_pair(SubsetFeatures(a, kept.kept0), SubsetFeatures(b, kept.kept1)), kept.kept0, kept.kept1);
      AddLeftOutMatches(kept, matches);
      return matches;
    };
  }
  return
      [match_pair = std::move(match_pair), budget = o.keypoint_budget](const ImageFeatures& a, const ImageFeatures& b) {
        const KeptKeypoints kept0 = SelectStrongestKeypoints(a, budget);
        const KeptKeypoints kept1 = SelectStrongestKeypoints(b, budget);
        if (kept0.IsAll() && kept1.IsAll()) return match_pair(a, b);
        return ExpandSubsetMatches(match_pair(SubsetFeatures(a, kept0), SubsetFeatures(b, kept1)), kept0, kept1);
      };
}

// The keypoints of `f` a budget of `budget` (0: all) gives to the matcher.
size_t KeypointsWithinBudget(const ImageFeatures& f, size_t budget) {
  return budget == 0 ? f.Size() : std::min(budget, f.Size());
}

PairMatcher MakeFullPairMatcher(const MatchOptions& o) {
  if (o.matcher == MatcherKind::kSceneGlue) {
    SceneGlueMatcherOptions options;
    options.weights_path = ResolveWeights(o.weights, kDefaultSiftWeights);
    SG_CHECK(!options.weights_path.empty(), "sceneglue matcher: no weights given and no shipped ", kDefaultSiftWeights,
             " found (use --weights)");
    options.precision = NameOf(o.precision);
    options.match_threshold = o.match_threshold;
    // Pairs side by side share the threads.
    const ThreadCountSource all_threads = ResolveThreadCount(o.threads);
    options.num_threads = o.parallel_pairs > 1 ? std::max(1, all_threads.threads / o.parallel_pairs) : o.threads;
    options.engine = o.engine;
    options.prune_visibility = o.prune_visibility;
    options.prune_signal = o.prune_signal;
    auto sceneglue = std::make_shared<SceneGlueMatcher>(options);
    // Which weights ran (the manifests in models/ record the same digest).
    std::cout << "sceneglue: weights " << options.weights_path << " (sha256 "
              << Sha256FileHex(options.weights_path).substr(0, 16) << "), engine " << o.engine << "\n";
    if (o.parallel_pairs > 1) {
      std::cout << "sceneglue: " << sceneglue->ResolvedPrecision() << ", " << o.parallel_pairs << " pairs at once x "
                << sceneglue->NumThreads() << " thread(s) each (" << all_threads.threads << " threads from "
                << all_threads.source << ")\n";
    } else {
      std::cout << "sceneglue: " << sceneglue->ResolvedPrecision() << ", " << sceneglue->NumThreads()
                << " threads (from " << sceneglue->ThreadSource() << ")\n";
    }
    return [sceneglue](const ImageFeatures& a, const ImageFeatures& b) { return sceneglue->Match(a, b); };
  }
  NearestNeighborOptions nn;
  nn.mutual_check = !o.no_mutual;
  nn.ratio_threshold = o.ratio;
  nn.distance_threshold = o.distance;
  nn.use_flann = o.flann;
  nn.Check();
  return [nn](const ImageFeatures& a, const ImageFeatures& b) { return MatchNearestNeighbor(a, b, nn); };
}

}  // namespace

PairMatcher MakePairMatcher(const MatchOptions& o) {
  const bool sceneglue = o.matcher == MatcherKind::kSceneGlue;
  const bool candidates = o.keypoint_selection == KeypointSelection::kCandidates;
  if (candidates && !sceneglue) {
    // nn matches every keypoint from the one GEMM a selection would cost.
  } else if (candidates && (o.keypoint_budget > 0 || o.candidate_min_similarity > 0)) {
    std::cout << "keypoint budget: per pair, the "
              << (o.keypoint_budget > 0 ? std::to_string(o.keypoint_budget) : "all")
              << " keypoints per image with the best descriptor similarity to the other image";
    if (o.candidate_min_similarity > 0) std::cout << " (at least " << o.candidate_min_similarity << ")";
    if (o.candidate_nn_ratio > 0) std::cout << "; the others by mutual nn, ratio " << o.candidate_nn_ratio;
    std::cout << "\n";
  } else if (o.keypoint_budget > 0) {
    std::cout << "keypoint budget: the strongest " << o.keypoint_budget << " per image\n";
  }
  return WithKeypointBudget(MakeFullPairMatcher(o), o);
}

// A worker's pairs, streamed from the list: only the pairs it owns are kept
// (memory O(list / N)), deduplicated in either order as CleanPairs does.
std::vector<ImagePair> OwnedPairs(const std::string& path, const WorkerSlot& slot, PairCleanupStats* stats) {
  std::vector<ImagePair> owned;
  std::unordered_set<std::string> seen;
  ForEachPair(path, [&](const std::string& a, const std::string& b) {
    if (a == b) {
      ++stats->self_pairs;
      return;
    }
    const std::string key = OrderFreePairKey(a, b);
    if (!slot.Owns(key)) return;
    if (!seen.insert(key).second) {
      ++stats->duplicate_pairs;
      return;
    }
    owned.emplace_back(a, b);
  });
  return owned;
}

// HLoc's keys replace '/' by '-', so `a/b.jpg` and `a-b.jpg` collide: one
// pair's matches would be stored once and read for both.
void CheckKeysAreDistinct(const std::vector<ImagePair>& pairs, const std::string& list) {
  std::unordered_map<std::string, const ImagePair*> by_key;
  for (const ImagePair& p : pairs) {
    const auto [it, inserted] = by_key.emplace(PairKey(p.first, p.second), &p);
    SG_CHECK(inserted || *it->second == p, list, ": pairs '", it->second->first, " ", it->second->second, "' and '",
             p.first, " ", p.second, "' have the same matches.h5 key ", it->first,
             " (HLoc's '/' -> '-' naming); rename one of the images");
  }
}

void MatchOptions::Check() const {
  SG_CHECK(!pairs.empty() && !features.empty() && !out.empty(), "match: --pairs, --features and --out are required");
  SG_CHECK(match_threshold < 0 || match_threshold <= 1, "match: --match-threshold must be in [0, 1], got ",
           match_threshold);
  SG_CHECK(ratio >= 0 && ratio <= 1, "match: --ratio must be in [0, 1] (0: off), got ", ratio);
  SG_CHECK(distance >= 0, "match: --distance must be >= 0 (0: off), got ", distance);
  SG_CHECK(threads >= 0, "match: --threads must be >= 0 (0: automatic), got ", threads);
  ParseInferenceEngine(engine, "match: --engine");
  CheckedPruningOptions(prune_visibility, prune_signal, "match: --prune-signal");
  SG_CHECK(cache_images >= 1 && shard_size >= 1, "match: --cache-images and --shard-size must be >= 1");
  SG_CHECK(candidate_min_similarity >= 0 && candidate_min_similarity <= 1,
           "match: --candidate-min-similarity must be in [0, 1] (0: off), got ", candidate_min_similarity);
  SG_CHECK(candidate_nn_ratio >= 0 && candidate_nn_ratio <= 1,
           "match: --candidate-nn-ratio must be in [0, 1] (0: off), got ", candidate_nn_ratio);

  SG_CHECK(parallel_pairs >= 1 && parallel_pairs <= kMaxParallelPairs, "match: --parallel-pairs must be in [1, ",
           kMaxParallelPairs, "], got ", parallel_pairs);
}

MatchSummary RunMatch(const MatchOptions& o) {
  o.Check();
  CheckOutputIsNotAnInput("--out", o.out,
                          {{"--features", o.features}, {"--features-ref", o.features_ref}, {"--pairs", o.pairs}});
  PairCleanupStats stats;
  const WorkerSlot slot = ParseWorkerSlot(o.worker);
  const std::vector<ImagePair> pairs =
      slot.IsSplit() ? OwnedPairs(o.pairs, slot, &stats) : CleanPairs(ReadPairsFile(o.pairs), &stats);
  CheckKeysAreDistinct(pairs, o.pairs);
  if (stats.self_pairs > 0) std::cerr << "warning: skipped " << stats.self_pairs << " self pairs\n";
  if (stats.duplicate_pairs > 0) std::cout << "removed " << stats.duplicate_pairs << " duplicate pairs\n";
  const FeatureFileReader query(o.features);
  const FeatureFileReader reference(o.features_ref.empty() ? o.features : o.features_ref);

  // A worker owns the pairs whose (order-free) key hashes to it.
  std::unique_ptr<WorkerSegments> segments;
  std::string write_path = o.out;
  size_t owned = pairs.size();
  auto owns = [&](const ImagePair& p) { return slot.Owns(OrderFreePairKey(p.first, p.second)); };
  auto in_segments = [&](const ImagePair& p) {
    return segments &&
           (segments->Contains(PairKey(p.first, p.second)) || segments->Contains(PairKey(p.second, p.first)));
  };
  if (slot.IsSplit()) {
    std::vector<ImagePair> mine;
    std::copy_if(pairs.begin(), pairs.end(), std::back_inserter(mine), owns);
    CheckNames(mine, query, reference);
    segments = std::make_unique<WorkerSegments>(slot.WorkerOutputPath(o.out), kMatchMarker);
    write_path = segments->NextPath();
    owned = std::count_if(pairs.begin(), pairs.end(), owns);
    if (std::none_of(pairs.begin(), pairs.end(), [&](const ImagePair& p) { return owns(p) && !in_segments(p); })) {
      std::cout << "worker " << slot.ToString() << " (" << slot.source << "): all " << owned << " of its pairs are in "
                << segments->Complete().size() << " segment(s) of " << slot.WorkerOutputPath(o.out) << "\n";
      return {segments->NumItems(), 0, 0, 0.0};
    }
  }
  if (!slot.IsSplit()) CheckNames(pairs, query, reference);
  const PairMatcher match_pair = MakePairMatcher(o);

  ShardedWriterOptions shard_options;
  shard_options.items_per_shard = o.shard_size;
  shard_options.options_signature = MatchOptionsSignature(o);
  ShardedH5Writer writer(write_path, kMatchMarker, shard_options);
  std::vector<ImagePair> todo;
  for (const auto& pair : pairs) {
    const auto& [a, b] = pair;
    if (owns(pair) && !in_segments(pair) && !writer.IsDone(PairKey(a, b)) && !writer.IsDone(PairKey(b, a))) {
      todo.emplace_back(a, b);
    }
  }
  std::cout << "matching " << todo.size() << " pairs with " << NameOf(o.matcher) << " (" << owned - todo.size()
            << " already in " << (segments ? "this worker's output" : o.out) << ")"
            << (segments ? " as worker " + slot.ToString() + " (" + slot.source + ") into " + write_path : "") << "\n";
  FeatureCache query_cache([&](const std::string& n) { return query.Read(n); }, o.cache_images);
  FeatureCache reference_cache([&](const std::string& n) { return reference.Read(n); }, o.cache_images);
  ProgressReporter progress("match", todo.size(), "pairs");
  size_t total_matches = 0, total_keypoints = 0, total_pruned = 0;
  // Groups of pairs: features read here (the caches are not thread-safe),
  // matched by parallel_pairs threads, written in list order.
  const size_t group_size = PairGroupSize(o.parallel_pairs);
  for (size_t begin = 0; begin < todo.size(); begin += group_size) {
    std::vector<LoadedPair> group;
    for (size_t k = begin; k < std::min(todo.size(), begin + group_size); ++k) {
      group.push_back({todo[k], query_cache.Get(todo[k].first), reference_cache.Get(todo[k].second)});
    }
    const std::vector<PairMatches> results = MatchPairGroup(group, o.parallel_pairs, match_pair);
    for (size_t k = 0; k < group.size(); ++k) {
      const auto& [a, b] = group[k].names;
      WritePairMatches(writer.ShardFile(), a, b, results[k]);
      writer.Committed(PairKey(a, b));
      total_matches += results[k].NumMatches();
      total_keypoints += KeypointsWithinBudget(*group[k].features0, o.keypoint_budget) +
                         KeypointsWithinBudget(*group[k].features1, o.keypoint_budget);
      total_pruned += results[k].num_pruned0 + results[k].num_pruned1;
      progress.Advance();
      MaybeAbortForTest(progress.Done());
    }
  }
  const double seconds = progress.Finish();
  std::cout << "writing " << write_path << "\n";
  const size_t in_file = writer.Finish() + (segments ? segments->NumItems() : 0);
  std::cout << "done: " << todo.size() << " pairs in " << FormatDuration(seconds) << ", " << std::fixed
            << std::setprecision(1) << (todo.empty() ? 0.0 : static_cast<double>(total_matches) / todo.size())
            << " matches per pair; " << in_file << " pairs in the file\n";
  if (total_pruned > 0) {
    std::cout << "visibility pruning: " << std::setprecision(1) << 100.0 * total_pruned / total_keypoints
              << "% of the keypoints matched left after the first blocks\n";
  }
  return {in_file, todo.size(), total_matches, seconds, total_keypoints, total_pruned};
}

std::string MatchOptionsSignature(const MatchOptions& o) {
  std::ostringstream s;
  s << "matcher=" << NameOf(o.matcher);
  if (o.matcher == MatcherKind::kSceneGlue) {
    s << " weights=" << ResolveWeights(o.weights, kDefaultSiftWeights) << " precision=" << NameOf(o.precision)
      << " match_threshold=" << o.match_threshold;
  } else {
    s << " ratio=" << o.ratio << " distance=" << o.distance << " mutual=" << !o.no_mutual << " flann=" << o.flann;
  }
  if (o.keypoint_budget > 0) s << " keypoint_budget=" << o.keypoint_budget;
  if (o.keypoint_selection != KeypointSelection::kStrongest) {  // absent: outputs of earlier versions resume
    s << " keypoint_selection=" << NameOf(o.keypoint_selection)
      << " candidate_min_similarity=" << o.candidate_min_similarity << " candidate_nn_ratio=" << o.candidate_nn_ratio;
  }
  if (o.matcher == MatcherKind::kSceneGlue && o.prune_visibility > 0) {  // absent: outputs of earlier versions resume
    s << " prune_visibility=" << o.prune_visibility << " prune_signal=" << o.prune_signal;
  }
  return s.str();
}

}  // namespace sceneglue
