// The option tables of the COLMAP steps: import, triangulate, colmap-match, sfm.
#include "pipelines/option_tables.h"
#include "pipelines/option_vocabulary.h"

namespace sceneglue {
namespace {

constexpr int kMaxItems = 1 << 20;
constexpr int kMaxPairsPerImage = 100000;
constexpr int kMaxImageSide = 1 << 16;
constexpr double kMaxErrorPx = 100;

const char* const kColmapBinaryHelp = "COLMAP binary (default: colmap in PATH)";

}  // namespace

const OptionTable<ImportStepOptions>& ImportOptionTable() {
  using O = ImportStepOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("database", &O::database, "COLMAP database (created if absent)").Required();
    t.Add("colmap_version", &O::colmap_version,
          "Layout of a new database: 3.8 | 3.9 | 3.10 | 3.11 | 3.12 | 3.13 | 4 (default: the installed colmap's)")
        .Choices({"3.8", "3.9", "3.10", "3.11", "3.12", "3.13", "4", "4.0", "4.1"});
    t.Add("colmap", &O::colmap, "COLMAP binary whose version picks the default layout (default: PATH)");
    t.Add("features", &O::features, "features.h5").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5").Required().ExistingFile();
    t.Add("pairs", &O::pairs, "Only these pairs (default: every pair the matches file holds)").ExistingFile();
    t.Add("camera_mode", &O::camera_mode, JoinChoices(CameraModeNames(), " | ")).Choices(CameraModeNames());
    t.Add("intrinsics", &O::intrinsics, "Known intrinsics list").ExistingFile();
    t.Add("min_match_score", &O::min_match_score, "Drop matches scoring below this").Range(0, 1);
    t.Add("skip_geometric_verification", &O::skip_verification, "Also write the matches as verified inliers");
    t.Add("overwrite", &O::overwrite, "Replace differing matches of a pair instead of failing");
    t.Add("only_new", &O::only_new,
          "Skip images that have keypoints and pairs that have matches in the database, unread (fast reruns)");
    return t;
  }();
  return table;
}

const OptionTable<TriangulateOptions>& TriangulateOptionTable() {
  using O = TriangulateOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("reference", &O::reference, "Reference COLMAP model (poses and intrinsics kept)").Required().ExistingDirectory();
    t.Add("images", &O::images, "Image root").Required().ExistingDirectory();
    t.Add("pairs", &O::pairs, "Pairs to match (e.g. from `sceneglue pairs poses`)").Required().ExistingFile();
    t.Add("features", &O::features, "features.h5").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5").Required().ExistingFile();
    t.Add("out", &O::out, "Output folder: database.db, model/").Required();
    const std::vector<VerificationMethod> allowed = {VerificationMethod::kPoses, VerificationMethod::kColmap,
                                                     VerificationMethod::kNone};
    t.Add("verification", &O::verification, "poses (epipolar check) | colmap | none")
        .Choices(VerificationMethodNames(allowed));
    t.Add("max_error", &O::max_error, "poses: epipolar threshold in pixels").Range(0.01, kMaxErrorPx);
    t.Add("colmap", &O::colmap, kColmapBinaryHelp);
    return t;
  }();
  return table;
}

const OptionTable<ColmapMatchOptions>& ColmapMatchOptionTable() {
  using O = ColmapMatchOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("database_path", &O::database_path, "COLMAP database with keypoints and descriptors")
        .Flag("--database_path")
        .Required();
    t.Add("exhaustive", &O::exhaustive, "Match every pair of images");
    t.Add("sequential", &O::sequential, "Match each image with the next --overlap images (by name)");
    t.Add("overlap", &O::overlap, "sequential: images after each image").Range(1, kMaxPairsPerImage);
    t.Add("quadratic_overlap", &O::quadratic_overlap, "sequential: also match i with i + 2^k").Flag("--quadratic_overlap");
    t.Add("match_list", &O::match_list, "Pairs to match: 'name1 name2' per line").Flag("--match_list").ExistingFile();
    // COLMAP's SIFT matching is ratio + mutual check: no --distance, --flann, --no-mutual.
    t.Include(MatcherOptionTable(), [](O& o) -> MatchOptions& { return o.match; }, {"distance", "no_mutual", "flann"});
    t.Find("ratio").help = "nn: Lowe ratio (0: off; COLMAP's SIFT matching: 0.8)";
    const std::vector<VerificationMethod> allowed = {VerificationMethod::kAuto, VerificationMethod::kColmap,
                                                     VerificationMethod::kOurs};
    t.Add("verification", &O::verification,
          "auto (colmap for 3.8 databases, ours for newer layouts) | colmap (matches_importer) | ours (OpenCV USAC)")
        .Choices(VerificationMethodNames(allowed));
    t.Add("colmap", &O::colmap, kColmapBinaryHelp);
    t.Add("overwrite", &O::overwrite, "Re-match pairs that already have matches");
    t.Add("batch_size", &O::batch_size, "Pairs per database transaction (a kill loses at most this many)")
        .Flag("--batch_size")
        .Range(1, kMaxItems);
    t.Add("keypoint_score", &O::keypoint_score, "Detection score given to COLMAP keypoints (COLMAP stores none)")
        .Flag("--keypoint_score")
        .Range(0.001, 1.0);
    t.Add("worker", &O::worker, "Cluster worker K/N (K from 0) or auto (Slurm array/srun, Open MPI or PMI variables): "
                                "match this share into DATABASE.matches.wKofN.h5 (the database is only read)");
    t.Add("merge_workers", &O::merge_workers,
          "Write the matches of N finished workers into the database (one writer), then verify")
        .Flag("--merge_workers")
        .Range(0, kMaxItems)
        .NoDefault();
    t.Add("refine", &O::refine,
          "After verification, refine the keypoints across the verified tracks (sub-pixel, appearance only) into a "
          "copy of the database (DATABASE.refined.db unless --refined_database); needs --image_path");
    t.AddAt<std::string>("image_path", [](O& o) -> std::string& { return o.refinement.image_path; },
                         "--refine: the images of the database")
        .Flag("--image_path");
    t.AddAt<std::string>("refined_database", [](O& o) -> std::string& { return o.refinement.output_path; },
                         "--refine: where the refined copy goes")
        .Flag("--refined_database");
    t.AddAt<bool>("refine_in_place", [](O& o) -> bool& { return o.refinement.in_place; },
                  "--refine: refine the database itself; its extracted keypoints are kept in it (--restore_keypoints)")
        .Flag("--refine_in_place");
    t.Add("restore_keypoints", &O::restore_keypoints, "Only put back the keypoints an in-place refinement replaced, then exit")
        .Flag("--restore_keypoints");
    t.Add("refined_max_error", &O::refined_max_error,
          "--refine: verify the matches again on the refined keypoints at this max error, pixels (0: keep the first "
          "verification's inliers; in place, the re-verified geometries stay after --restore_keypoints)")
        .Flag("--refined_max_error")
        .Range(0, kMaxErrorPx);
    t.Include(KeypointRefinementOptionTable(),
              [](O& o) -> KeypointRefinementOptions& { return o.refinement.refinement; });
    return t;
  }();
  return table;
}

const OptionTable<SfmOptions>& SfmOptionTable() {
  using O = SfmOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("images", &O::images, "Image root folder (recursive)").Required().ExistingDirectory();
    t.Add("out", &O::out, "Workspace folder (resumes what is there)").Required();
    t.Add("pairs", &O::pairs, "HLoc pair file (default: generated by --pairs-from)").ExistingFile();
    t.Add("pairs_from", &O::pairs_from, JoinChoices(PairMethodNames(ImagePairMethods()), " | ") + " (VLAD over the SIFT)")
        .Choices(PairMethodNames(ImagePairMethods()));
    t.Add("loop_closure", &O::loop_closure, "sequential: add each image's top-k VLAD neighbours (0: off)")
        .Range(0, kMaxPairsPerImage);
    t.Add("num_matched", &O::num_matched, "sequential: images after each image; retrieval: top-k")
        .Range(1, kMaxPairsPerImage);
    t.Add("conf", &O::conf, "Extractor").Choices({"sift"});
    t.Add("max_keypoints", &O::max_keypoints, "Keypoints per image").Range(16, kMaxImageSide);
    t.Add("sift_contrast_threshold", &O::sift_contrast_threshold,
          ExtractOptionTable().FindKeyword("sift_contrast_threshold")->help);
    t.Add("resize_max", &O::resize_max, ExtractOptionTable().FindKeyword("resize_max")->help).Range(-1, kMaxImageSide);
    // The matcher's options with sfm's defaults (pipelines/sfm.h).
    t.Add("matcher", &O::matcher, "sceneglue | nn").Choices(MatcherKindNames());
    t.Add("weights", &O::weights, "SceneGlue weights (default: the shipped SIFT model)");
    t.Add("precision", &O::precision, MatcherOptionTable().FindKeyword("precision")->help).Choices(PrecisionChoiceNames());
    t.Add("keypoint_budget", &O::keypoint_budget, MatcherOptionTable().FindKeyword("keypoint_budget")->help)
        .Range(0, kMaxItems);
    t.Add("keypoint_selection", &O::keypoint_selection, MatcherOptionTable().FindKeyword("keypoint_selection")->help)
        .Choices({"strongest", "candidates"});
    t.Add("candidate_min_similarity", &O::candidate_min_similarity,
          MatcherOptionTable().FindKeyword("candidate_min_similarity")->help)
        .Range(0, 1);
    t.Add("candidate_nn_ratio", &O::candidate_nn_ratio, MatcherOptionTable().FindKeyword("candidate_nn_ratio")->help)
        .Range(0, 1);
    t.Add("parallel_pairs", &O::parallel_pairs, MatcherOptionTable().FindKeyword("parallel_pairs")->help)
        .Range(1, kMaxParallelPairs);
    t.Add("ratio", &O::ratio, "nn: Lowe ratio (the mutual check is always on)").Range(0, 1);
    t.Add("camera_mode", &O::camera_mode, JoinChoices(CameraModeNames(), " | ")).Choices(CameraModeNames());
    t.Add("intrinsics", &O::intrinsics, "Known intrinsics: 'name MODEL W H params...' per line").ExistingFile();
    t.AddView(
        "fixed_intrinsics", OptionType::kBool, [](const O& o) -> OptionValue { return !o.refine_intrinsics; },
        [](O& o, const OptionValue& v) { o.refine_intrinsics = !std::get<bool>(v); },
        "Keep focal length and distortion fixed in bundle adjustment");
    const std::vector<VerificationMethod> allowed = {VerificationMethod::kColmap, VerificationMethod::kOurs,
                                                     VerificationMethod::kNone};
    t.Add("verification", &O::verification, "colmap (matches_importer) | ours (OpenCV USAC) | none")
        .Choices(VerificationMethodNames(allowed));
    t.Add("mapper", &O::mapper, JoinChoices(MapperKindNames(), " | ")).Choices(MapperKindNames());
    t.Add("report", &O::report, "Write WS/report.html at the end (sceneglue report)").Negatable();
    t.Add("refine", &O::refine,
          "Refine the matched keypoints across tracks before mapping (sceneglue refine; --no-refine maps the "
          "keypoints as extracted)")
        .Negatable();
    t.Add("refined_max_error", &O::refined_max_error,
          "--refine: verify the matches again on the refined keypoints at this max error, pixels (0: keep the first "
          "verification's inliers)")
        .Range(0, kMaxErrorPx);
    t.Include(KeypointRefinementOptionTable(), [](O& o) -> KeypointRefinementOptions& { return o.refinement; });
    t.Add("import_batch_size", &O::import_batch_size, "Database rows per transaction").Range(1, kMaxItems);
    t.Add("colmap", &O::colmap, kColmapBinaryHelp);
    t.Add("verbose_colmap", &O::echo_colmap, "Copy COLMAP's log to stderr (it is always in WS/colmap.log)");
    return t;
  }();
  return table;
}

}  // namespace sceneglue
