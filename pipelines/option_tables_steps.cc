// The option tables of the feature steps: extract, match, pairs, merge, refine,
// and the matcher and refinement groups other tables include.
#include "matcher/inference_engine.h"
#include "matcher/visibility_pruning.h"
#include "pipelines/option_tables.h"
#include "pipelines/option_vocabulary.h"

namespace sceneglue {
namespace {

constexpr int kMaxThreads = 1024;
constexpr int kMaxItems = 1 << 20;  // shard sizes, caches, batch sizes
constexpr int kMaxPairsPerImage = 100000;
constexpr int kMaxImageSide = 1 << 16;

}  // namespace

const OptionTable<KeypointRefinementOptions>& KeypointRefinementOptionTable() {
  using O = KeypointRefinementOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("max_shift", &O::max_shift_px, "Refinement: largest move of a keypoint per coordinate, pixels");
    t.Add("patch_size", &O::patch_size, "Refinement: patch samples per side (odd)");
    t.Add("patch_scale", &O::patch_scale,
          "Refinement: patch side over the keypoint's diameter (its sample spacing clamped to 0.5-3 px)");
    t.Add("consistent_scale", &O::consistent_scale,
          "Refinement: a track's patches cover the same surface (spacing and blur scaled by each keypoint's size over "
          "the anchor's); --no-consistent-scale: each keypoint's own spacing, one blur")
        .Negatable();
    t.Add("max_sample_spacing", &O::max_sample_spacing_px, "Refinement: largest spacing of a patch's samples, pixels");
    t.Add("smoothing_sigma", &O::smoothing_sigma, "Refinement: blur of the images in the fine pass, pixels");
    t.Add("coarse_smoothing_sigma", &O::coarse_smoothing_sigma,
          "Refinement: blur of the images in the coarse pass, pixels (0: no coarse pass)");
    t.Add("max_deformation", &O::max_deformation,
          "Refinement: bound of each entry of a patch's affine deformation (foreshortening between views)");
    t.Add("coarse_patch_size", &O::coarse_patch_size,
          "Refinement: samples per side of the coarse pass's patch, over the same area (0: --patch-size)");
    t.Add("max_photometric_change", &O::max_photometric_change,
          "Refinement: bound of a patch's solved gain and bias on its normalised intensities (0: none)");
    t.Add("window_sigma", &O::window_sigma,
          "Refinement: Gaussian weight over the patch, sigma in patch half-widths (0: uniform)");
    t.Add("min_ncc", &O::min_ncc, "Refinement: keep a shift only at this NCC with the anchor or more");
    t.Add("split_inconsistent_tracks", &O::split_inconsistent_tracks,
          "Refinement: split components with two keypoints of one image into consistent tracks "
          "(--no-split-inconsistent-tracks: drop them)")
        .Negatable();
    t.Add("max_track_size", &O::max_track_size, "Refinement: larger tracks are split");
    return t;
  }();
  return table;
}

const OptionTable<MatchOptions>& MatcherOptionTable() {
  using O = MatchOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.AddChoice("matcher", &O::matcher, MatcherKinds(), "sceneglue | nn");
    t.Add("weights", &O::weights, "SceneGlue weights (default: the shipped SIFT model)");
    t.AddChoice("precision", &O::precision, PrecisionChoices(),
                "SceneGlue precision: " + JoinChoices(PrecisionChoiceNames(), " | "));
    t.Add("match_threshold", &O::match_threshold, "SceneGlue match threshold (default: the weights' config)")
        .Range(-1, 1)
        .NoDefault();
    t.Add("ratio", &O::ratio, "nn: Lowe ratio (0: off; HLoc NN-ratio: 0.8)").Range(0, 1);
    t.Add("threads", &O::threads,
          "SceneGlue threads (0: OMP_NUM_THREADS, else SLURM_CPUS_PER_TASK, else the CPUs this process may use)")
        .Range(0, kMaxThreads);
    t.Add("engine", &O::engine,
          "SceneGlue inference: fast (fused attention and Sinkhorn) | reference (libtorch throughout)")
        .Choices(InferenceEngineNames());
    t.Add("keypoint_budget", &O::keypoint_budget,
          "Match only each image's strongest N keypoints (by score, then scale; 0: all). Matching time grows with "
          "N^2: trade completeness for time")
        .Range(0, kMaxItems);
    t.AddChoice(
        "keypoint_selection", &O::keypoint_selection, KeypointSelections(),
        "Which keypoints --keypoint-budget keeps: strongest (each image's own) | candidates (SceneGlue, per pair: "
        "the best descriptor similarity to the other image, one cheap GEMM per pair; nn ignores it)");
    t.Add("candidate_min_similarity", &O::candidate_min_similarity,
          "candidates: also leave out keypoints whose best similarity to the other image is below this (0: off), so "
          "pairs that overlap little cost less")
        .Range(0, 1);
    t.Add("candidate_nn_ratio", &O::candidate_nn_ratio,
          "candidates: match the keypoints the budget leaves out by mutual nearest neighbour with this Lowe ratio, "
          "from the same GEMM (0: they stay unmatched)")
        .Range(0, 1);
    t.Add("parallel_pairs", &O::parallel_pairs,
          "Pairs matched at once, sharing --threads (for many cores, where one pair scales worse; no faster on 2 "
          "cores, docs/BENCHMARKS.md)")
        .Range(1, kMaxParallelPairs);
    t.Add("prune_visibility", &O::prune_visibility,
          "SceneGlue: after half the layers, drop keypoints whose --prune-signal is below this from the rest (they "
          "come back unmatched; 0: off; assignment: 0.003-0.01, docs/BENCHMARKS.md)")
        .Range(0, 0.999);
    t.Add("prune_signal", &O::prune_signal,
          "What --prune-visibility thresholds: assignment (the dual softmax of the intermediate features' "
          "similarities) | visibility (the visibility decoder on them)")
        .Choices(PruningSignalNames());
    t.Add("distance", &O::distance, "nn: max descriptor distance (0: off; HLoc NN-superpoint: 0.7)").Range(0, 2);
    t.Add("no_mutual", &O::no_mutual, "nn: drop the mutual check");
    t.Add("flann", &O::flann, "nn: approximate search with FLANN k-d trees (large keypoint sets)");
    return t;
  }();
  return table;
}

const OptionTable<ExtractOptions>& ExtractOptionTable() {
  using O = ExtractOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("images", &O::images, "Image root folder (listed recursively)")
        .Alias("--image_path")
        .Required()
        .ExistingDirectory();
    t.Add("image_list", &O::image_list, "Only these images (paths relative to --images, one per line)").ExistingFile();
    t.AddChoice("conf", &O::conf, ExtractorConfs({}), "Extractor: " + JoinChoices(ExtractorConfNames(), " | "));
    t.Add("weights", &O::weights, "Weights for superpoint_ms");
    t.Add("max_keypoints", &O::max_keypoints, "Strongest keypoints kept per image (-1: all)").Range(-1, kMaxItems);
    t.Add("resize_max", &O::resize_max,
          "Long-side limit in pixels (0: none; -1: the extractor's, sift 1600, "
          "superpoint_ms 1024)")
        .Range(-1, kMaxImageSide);
    t.Add("sift_contrast_threshold", &O::sift_contrast_threshold,
          "SIFT detection threshold, OpenCV's contrastThreshold (-1: 0.04, OpenCV's and Lowe's; 0.02 is COLMAP's "
          "peak_threshold 0.02 / 3 octave layers: more keypoints in low-contrast images)");
    t.Add("resize_force", &O::resize_force, "Also upscale images smaller than --resize-max");
    t.Add("apply_exif_orientation", &O::exif,
          "Rotate images by their EXIF orientation (default: ignore it, as COLMAP does)");
    t.Add("out", &O::out, "Output features.h5 (existing images are kept and skipped)").Required();
    t.Add("shard_size", &O::shard_size, "Items per committed shard: a kill loses at most this many")
        .Range(1, kMaxItems);
    t.Add("worker", &O::worker,
          "Cluster worker K/N (K from 0) or auto (Slurm array/srun, Open MPI or PMI variables): "
          "extract this worker's share into OUT's .wKofN file; then `sceneglue merge`");
    return t;
  }();
  return table;
}

const OptionTable<MatchOptions>& MatchOptionTable() {
  using O = MatchOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("pairs", &O::pairs, "HLoc pair file: 'name0 name1' per line").Required().ExistingFile();
    t.Add("features", &O::features, "features.h5 of the first names").Required().ExistingFile();
    t.Add("features_ref", &O::features_ref, "features.h5 of the second names (default: --features)").ExistingFile();
    t.Include(MatcherOptionTable(), [](O& o) -> O& { return o; });
    t.Add("cache_images", &O::cache_images, "Images kept in memory per features file").Range(1, kMaxItems);
    t.Add("out", &O::out, "Output matches.h5 (existing pairs are kept and skipped)").Required();
    t.Add("worker", &O::worker,
          "Cluster worker K/N (K from 0) or auto (Slurm array/srun, Open MPI or PMI variables): "
          "match this worker's share of the pairs into OUT's .wKofN file; then `sceneglue merge`");
    t.Add("shard_size", &O::shard_size, "Items per committed shard: a kill loses at most this many")
        .Range(1, kMaxItems);
    return t;
  }();
  return table;
}

const OptionTable<PairsOptions>& PairsOptionTable() {
  using O = PairsOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.AddChoice("method", &O::method, PairMethods({}), JoinChoices(PairMethodNames({}), " | ")).Required().Positional();
    t.Add("features", &O::features, "retrieval: features.h5 (RootSIFT) of all images").ExistingFile();
    t.Add("clusters", &O::clusters, "retrieval: VLAD vocabulary size").Range(2, 4096);
    t.Add("images", &O::images, "Image root (all images, recursive)").Alias("--image_path").ExistingDirectory();
    t.Add("image_list", &O::image_list, "Image names, one per line").ExistingFile();
    t.Add("ref_list", &O::ref_list, "exhaustive / retrieval: pair every image with these instead (database)")
        .ExistingFile();
    t.Add("reference", &O::model, "covisibility / poses: the COLMAP model folder").Alias("--model").ExistingDirectory();
    t.Add("num_matched", &O::num_matched, "Pairs per image (sequential: overlap)").Range(1, kMaxPairsPerImage);
    t.Add("max_angle", &O::max_angle, "poses: max viewing-angle difference, degrees").Range(0, 180);
    t.Add("quadratic", &O::quadratic, "sequential: also pair i with i + 2^k");
    t.Add("loop_closure", &O::loop_closure, "sequential: add each image's top-k VLAD neighbours (needs --features)")
        .Range(0, kMaxPairsPerImage);
    t.Add("out", &O::out, "Output pair file").Required();
    return t;
  }();
  return table;
}

const OptionTable<MergeOptions>& MergeOptionTable() {
  using O = MergeOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("out", &O::out, "The --out the workers were given (features.h5 or matches.h5)").Required();
    t.Add("workers", &O::workers, "N, the number of workers").Required().Range(1, kMaxItems);
    t.Add("pairs", &O::pairs, "Check that every pair of this list was matched").ExistingFile();
    t.Add("images", &O::images, "Check that every image of this folder was extracted").ExistingDirectory();
    t.Add("image_list", &O::image_list, "Check that every image of this list was extracted").ExistingFile();
    return t;
  }();
  return table;
}

const OptionTable<RefineOptions>& RefineOptionTable() {
  using O = RefineOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("features", &O::features, "features.h5 (HLoc layout)").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5 (raw or verified)").ExistingFile();
    t.Add("database", &O::database,
          "Instead of --matches: a COLMAP database of these features whose verified inlier matches form the tracks; "
          "the refined keypoints are written into it too (the extracted ones kept, as colmap-match "
          "--restore_keypoints restores them)")
        .Alias("--database_path")
        .ExistingFile();
    t.Add("pairs", &O::pairs, "Pairs to read (default: every image pair the matches file holds)").ExistingFile();
    t.Add("images", &O::images, "Image root").Alias("--image_path").Required().ExistingDirectory();
    t.Add("out", &O::out, "Refined features.h5 (keypoints replaced, the rest copied)").Required();
    t.Include(KeypointRefinementOptionTable(), [](O& o) -> KeypointRefinementOptions& { return o.refinement; });
    t.Add("min_match_score", &O::min_match_score, "Matches scoring below this join no track").Range(0, 1);
    t.AddAt<int>(
         "threads", [](O& o) -> int& { return o.refinement.threads; }, "Threads (0: all cores)")
        .Range(0, kMaxThreads);
    return t;
  }();
  return table;
}

}  // namespace sceneglue
