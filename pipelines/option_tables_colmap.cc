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
    t.Add("database", &O::database, "COLMAP database (created if absent)").Alias("--database_path").Required();
    t.Add("colmap_version", &O::colmap_version,
          "Layout of a new database: 3.8 | 3.9 | 3.10 | 3.11 | 3.12 | 3.13 | 4 (default: the installed colmap's)")
        .Choices({"3.8", "3.9", "3.10", "3.11", "3.12", "3.13", "4", "4.0", "4.1"});
    t.Add("colmap", &O::colmap, "COLMAP binary whose version picks the default layout (default: PATH)");
    t.Add("features", &O::features, "features.h5").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5").Required().ExistingFile();
    t.Add("pairs", &O::pairs, "Only these pairs (default: every pair the matches file holds)").ExistingFile();
    t.AddChoice("camera_mode", &O::camera_mode, CameraModes(), JoinChoices(CameraModeNames(), " | "));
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
    t.Add("reference", &O::reference, "Reference COLMAP model (poses and intrinsics kept)")
        .Required()
        .ExistingDirectory();
    t.Add("images", &O::images, "Image root").Alias("--image_path").Required().ExistingDirectory();
    t.Add("pairs", &O::pairs, "Pairs to match (e.g. from `sceneglue pairs poses`)").Required().ExistingFile();
    t.Add("features", &O::features, "features.h5").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5").Required().ExistingFile();
    t.Add("out", &O::out, "Output folder: database.db, model/").Alias("--output_path").Required();
    const std::vector<VerificationMethod> allowed = {VerificationMethod::kPoses, VerificationMethod::kColmap,
                                                     VerificationMethod::kNone};
    t.AddChoice("verification", &O::verification, VerificationMethods(allowed),
                "poses (epipolar check) | colmap | none");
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
    // COLMAP's spellings (--database_path, --match_list, ...) are aliases of ours.
    t.Add("database", &O::database_path, "COLMAP database with keypoints and descriptors")
        .Alias("--database_path")
        .Required();
    t.Add("exhaustive", &O::exhaustive, "Match every pair of images");
    t.Add("sequential", &O::sequential, "Match each image with the next --num-matched images (by name)");
    t.Add("num_matched", &O::overlap, "sequential: images after each image")
        .Alias("--overlap")
        .Range(1, kMaxPairsPerImage);
    t.Add("quadratic_overlap", &O::quadratic_overlap, "sequential: also match i with i + 2^k")
        .Alias("--quadratic_overlap");
    t.Add("match_list", &O::match_list, "Pairs to match: 'name1 name2' per line").Alias("--match_list").ExistingFile();
    // COLMAP's SIFT matching is ratio + mutual check: no --distance, --flann, --no-mutual.
    t.Include(MatcherOptionTable(), [](O& o) -> MatchOptions& { return o.match; }, {"distance", "no_mutual", "flann"});
    t.Find("ratio").help = "nn: Lowe ratio (0: off; COLMAP's SIFT matching: 0.8)";
    const std::vector<VerificationMethod> allowed = {VerificationMethod::kAuto, VerificationMethod::kColmap,
                                                     VerificationMethod::kOurs};
    t.AddChoice(
        "verification", &O::verification, VerificationMethods(allowed),
        "auto (colmap for 3.8 databases, ours for newer layouts) | colmap (matches_importer) | ours (OpenCV USAC)");
    t.Add("colmap", &O::colmap, kColmapBinaryHelp);
    t.Add("overwrite", &O::overwrite, "Re-match pairs that already have matches");
    t.Add("batch_size", &O::batch_size, "Pairs per database transaction (a kill loses at most this many)")
        .Alias("--batch_size")
        .Range(1, kMaxItems);
    t.Add("keypoint_score", &O::keypoint_score, "Detection score given to COLMAP keypoints (COLMAP stores none)")
        .Alias("--keypoint_score")
        .Range(0.001, 1.0);
    t.Add("worker", &O::worker,
          "Cluster worker K/N (K from 0) or auto (Slurm array/srun, Open MPI or PMI variables): "
          "match this share into DATABASE.matches.wKofN.h5 (the database is only read)");
    t.Add("merge_workers", &O::merge_workers,
          "Write the matches of N finished workers into the database (one writer), then verify")
        .Alias("--merge_workers")
        .Range(0, kMaxItems)
        .NoDefault();
    t.Add("refine", &O::refine,
          "After verification, refine the keypoints across the verified tracks (sub-pixel, appearance only) into a "
          "copy of the database (DATABASE.refined.db unless --refined-database); needs --images");
    t.AddAt<std::string>(
         "images", [](O& o) -> std::string& { return o.refinement.image_path; }, "--refine: the images of the database")
        .Alias("--image_path");
    t.AddAt<std::string>(
         "refined_database", [](O& o) -> std::string& { return o.refinement.output_path; },
         "--refine: where the refined copy goes")
        .Alias("--refined_database");
    t.AddAt<bool>(
         "refine_in_place", [](O& o) -> bool& { return o.refinement.in_place; },
         "--refine: refine the database itself; its extracted keypoints are kept in it (--restore-keypoints)")
        .Alias("--refine_in_place");
    t.Add("restore_keypoints", &O::restore_keypoints,
          "Only put back the keypoints an in-place refinement replaced, then exit")
        .Alias("--restore_keypoints");
    t.Add("refined_max_error", &O::refined_max_error,
          "--refine: verify the matches again on the refined keypoints at this max error, pixels (0: keep the first "
          "verification's inliers; in place, the re-verified geometries stay after --restore-keypoints)")
        .Alias("--refined_max_error")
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
    t.Add("images", &O::images, "Image root folder (recursive)").Alias("--image_path").Required().ExistingDirectory();
    t.Add("out", &O::out, "Workspace folder (resumes what is there)").Alias("--output_path").Required();
    t.Add("pairs", &O::pairs, "HLoc pair file (default: generated by --pairs-from)").ExistingFile();
    t.AddChoice("pairs_from", &O::pairs_from, PairMethods(ImagePairMethods()),
                JoinChoices(PairMethodNames(ImagePairMethods()), " | ") + " (VLAD over the SIFT)");
    t.Add("loop_closure", &O::loop_closure, "sequential: add each image's top-k VLAD neighbours (0: off)")
        .Range(0, kMaxPairsPerImage);
    t.Add("num_matched", &O::num_matched, "sequential: images after each image; retrieval: top-k")
        .Range(1, kMaxPairsPerImage);
    // The extraction's and the matcher's own options, with sfm's defaults (pipelines/sfm.h).
    t.Include(ExtractOptionTable(), [](O& o) -> ExtractOptions& { return o.extract; },
              {"images", "image_list", "weights", "out", "shard_size", "worker"});
    t.Find("conf").Choices({"sift"});
    t.Find("max_keypoints").Range(16, kMaxImageSide).help = "Keypoints per image";
    t.Include(MatcherOptionTable(), [](O& o) -> MatchOptions& { return o.match; });
    t.AddChoice("camera_mode", &O::camera_mode, CameraModes(), JoinChoices(CameraModeNames(), " | "));
    t.Add("intrinsics", &O::intrinsics, "Known intrinsics: 'name MODEL W H params...' per line").ExistingFile();
    t.AddView(
        "fixed_intrinsics", OptionType::kBool, [](const O& o) -> OptionValue { return !o.refine_intrinsics; },
        [](O& o, const OptionValue& v) { o.refine_intrinsics = !std::get<bool>(v); },
        "Keep focal length and distortion fixed in bundle adjustment");
    const std::vector<VerificationMethod> allowed = {VerificationMethod::kColmap, VerificationMethod::kOurs,
                                                     VerificationMethod::kNone};
    t.AddChoice("verification", &O::verification, VerificationMethods(allowed),
                "colmap (matches_importer) | ours (OpenCV USAC) | none");
    t.AddChoice("mapper", &O::mapper, MapperKinds(), JoinChoices(MapperKindNames(), " | "));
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

const OptionTable<DemoOptions>& DemoOptionTable() {
  using O = DemoOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("out", &O::out, "Output folder (reruns resume)");
    t.Add("num_images", &O::num_images, "Rendered views").Range(3, 200);
    t.Add("num_queries", &O::num_queries, "Held-out query views to localize").Range(0, 100);
    t.Add("seed", &O::seed, "Scene seed");
    t.AddChoice("matcher", &O::matcher, MatcherKinds(), "sceneglue | nn");
    t.Add("max_keypoints", &O::max_keypoints, "SIFT keypoints per image").Range(64, 16384);
    t.Add("colmap", &O::colmap, kColmapBinaryHelp);
    t.Add("report", &O::report, "Write OUT/report.html at the end (sceneglue report)").Negatable();
    return t;
  }();
  return table;
}

}  // namespace sceneglue
