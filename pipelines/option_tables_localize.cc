// The option tables of localization and of the report page.
#include "pipelines/option_tables.h"
#include "pipelines/option_vocabulary.h"

namespace sceneglue {
namespace {

constexpr int kMaxThreads = 1024;

}  // namespace

const OptionTable<LocalizeOptions>& LocalizeOptionTable() {
  using O = LocalizeOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("reference", &O::reference, "Reference COLMAP model").Required().ExistingDirectory();
    t.Add("queries", &O::queries, "Query list(s) with intrinsics, 'name MODEL W H params...' (a glob is allowed)")
        .Required();
    t.Add("pairs", &O::pairs, "Retrieval pairs: 'query reference' per line").Required().ExistingFile();
    t.Add("features", &O::features, "features.h5 holding the queries").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5 of the pairs").Required().ExistingFile();
    t.Add("out", &O::out, "Poses file: 'name qw qx qy qz tx ty tz' (cam_from_world)").Required();
    t.Add("log", &O::log, "Per-query JSON log (default: OUT_logs.json)");
    t.Add("threshold", &O::threshold, "RANSAC reprojection threshold, pixels").Range(0.1, 1000);
    t.Add("covisibility_clustering", &O::covisibility_clustering,
          "Localize against each covisibility cluster, keep the best");
    t.Add("refine", &O::refine,
          "Refine the query keypoints against the reference observations they match before PnP (sub-pixel, "
          "appearance only); needs --images");
    t.Add("images", &O::images, "--refine: root folder of the query image names").Alias("--image_path");
    t.Add("features_ref", &O::features_ref,
          "--refine: the reference images' features (their keypoint scales and orientations; default: --features)");
    t.Add("images_ref", &O::images_ref, "--refine: root folder of the reference image names (default: --images)");
    t.Include(KeypointRefinementOptionTable(), [](O& o) -> KeypointRefinementOptions& { return o.refinement; });
    t.Add("skip_failed", &O::skip_failed, "Omit queries without a pose (default: top retrieved image's pose)");
    t.AddChoice("names", &O::names, PoseNameFormats(), "Names written: basename | camera (parent/basename) | full");
    t.AddView(
        "prepend_camera_name", OptionType::kBool,
        [](const O& o) -> OptionValue { return o.names == PoseNameFormat::kCamera; },
        [](O& o, const OptionValue& v) {
          if (std::get<bool>(v)) o.names = PoseNameFormat::kCamera;
        },
        "Same as --names camera (HLoc's prepend_camera_name)");
    t.Add("threads", &O::threads, "Worker threads (0: all cores)").Range(0, kMaxThreads);
    return t;
  }();
  return table;
}

const OptionTable<LocalizeInlocOptions>& LocalizeInlocOptionTable() {
  using O = LocalizeInlocOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("dataset", &O::dataset, "InLoc root (database/cutouts, database/alignments, query)")
        .Required()
        .ExistingDirectory();
    t.Add("pairs", &O::pairs, "Retrieval pairs: 'query cutout' per line").Required().ExistingFile();
    t.Add("features", &O::features, "features.h5 of queries and cutouts").Required().ExistingFile();
    t.Add("matches", &O::matches, "matches.h5 of the pairs").Required().ExistingFile();
    t.Add("out", &O::out, "Poses file").Required();
    t.Add("threshold", &O::threshold, "RANSAC threshold, pixels (full-resolution queries)").Range(0.1, 1000);
    t.Add("skip_matches", &O::skip_matches, "Ignore cutouts with fewer matches").Range(0, 1 << 20);
    t.Add("query_focal", &O::query_focal, "Query focal length in pixels (default: 4032 * 28 / 36)").Range(1, 1e6);
    t.AddChoice("names", &O::names, {{PoseNameFormat::kBasename, "basename"}, {PoseNameFormat::kFull, "full"}},
                "Names written: basename | full");
    t.AddView(
        "full_names", OptionType::kBool, [](const O& o) -> OptionValue { return o.names == PoseNameFormat::kFull; },
        [](O& o, const OptionValue& v) {
          if (std::get<bool>(v)) o.names = PoseNameFormat::kFull;
        },
        "Same as --names full");
    return t;
  }();
  return table;
}

const OptionTable<ReportOptions>& ReportOptionTable() {
  using O = ReportOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.Add("workspace", &O::workspace, "sfm / batch scene workspace, demo folder, or batch summary .csv").Positional();
    t.Add("database", &O::database, "COLMAP database (e.g. what colmap-match filled)").Alias("--database_path");
    t.Add("model", &O::model, "Sparse model folder of the database (mapper output)");
    t.Add("images", &O::images, "Image root folder (thumbnails, match pictures)")
        .Alias("--image_path")
        .ExistingDirectory();
    t.Add("poses", &O::poses, "Localization: poses file written by localize / localize-inloc");
    t.Add("logs", &O::logs, "Localization: its log (default POSES_logs.json)");
    t.Add("reference", &O::reference, "Localization: the reference model the queries were localized in");
    t.Add("gt", &O::gt, "Localization: GT poses file (name qw qx qy qz tx ty tz)");
    t.Add("gt_model", &O::gt_model, "Localization: GT model the reference is aligned to before comparing");
    t.Add("queries", &O::queries, "Localization inlier pictures: the query intrinsics list");
    t.Add("pairs", &O::pairs, "Localization inlier pictures: the query pairs");
    t.Add("features", &O::features, "Localization inlier pictures: the query features.h5");
    t.Add("matches", &O::matches, "Localization inlier pictures: the query matches.h5");
    t.Add("query_images", &O::query_images, "Localization inlier pictures: folder of the query names");
    t.Add("threshold", &O::threshold_px, "Localization: inlier reprojection error (px)").Range(0.01, 1000);
    t.Add("out", &O::out, "Output page (default WS/report.html or beside the database / poses)");
    t.Add("title", &O::title, "Page title");
    t.AddAt<size_t>(
        "max_points", [](O& o) -> size_t& { return o.limits.max_points; }, "3D points drawn (subsampled above)");
    t.AddAt<size_t>(
        "max_thumbnails", [](O& o) -> size_t& { return o.limits.max_thumbnails; }, "Images with a thumbnail");
    t.AddAt<size_t>(
        "pair_pictures", [](O& o) -> size_t& { return o.limits.max_pair_pictures; },
        "Match pictures (best, weakest, unverified pairs)");
    return t;
  }();
  return table;
}

}  // namespace sceneglue
