#include "pipelines/sfm.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "pipelines/extract.h"
#include "pipelines/match.h"
#include "pipelines/reconstruct.h"
#include "pipelines/verify.h"
#include "pipelines/option_vocabulary.h"
#include "colmap_bridge/database.h"
#include "colmap_bridge/database_import.h"
#include "colmap_bridge/geometric_verification.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "features/feature_file.h"
#include "features/image_list.h"
#include "pairs/pair_file.h"
#include "pairs/pair_generation.h"
#include "pairs/vlad_retrieval.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/file_utils.h"
#include "util/stage_runner.h"
#include "pipelines/refine.h"
#include "pipelines/report.h"
#include "sceneglue/version.h"
#include "util/command_line.h"
#include <sstream>

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

constexpr int kNumStages = 6;

// Markers of finished stages whose output cannot tell by itself.
std::string Marker(const fs::path& ws, const std::string& stage) { return (ws / ".stages" / (stage + ".done")).string(); }

bool AllImagesExtracted(const std::string& path, const std::vector<std::string>& images) {
  if (!fs::exists(path)) return false;
  const FeatureFileReader reader(path);
  for (const std::string& name : images) {
    if (!reader.Has(name)) return false;
  }
  return true;
}


// Test hook: $SCENEGLUE_TEST_ABORT_IMPORT_AFTER = N aborts after the N-th
// committed batch of matches, to test that a rerun completes the database.
void MaybeAbortImportForTest(size_t batches) {
  const char* env = std::getenv("SCENEGLUE_TEST_ABORT_IMPORT_AFTER");
  if (env && std::atol(env) > 0 && batches >= static_cast<size_t>(std::atol(env))) std::abort();
}

}  // namespace

void SfmOptions::Check() const {
  SG_CHECK(fs::is_directory(images), "sfm: image folder ", images, " does not exist");
  SG_CHECK(!out.empty(), "sfm: --out is required");
  SG_CHECK(pairs.empty() || fs::exists(pairs), "sfm: pair file ", pairs, " does not exist");
  ParsePairMethod(pairs_from, ImagePairMethods());
  SG_CHECK(num_matched >= 1, "sfm: --num-matched must be >= 1");
  SG_CHECK(loop_closure >= 0, "sfm: --loop-closure must be >= 0");
  ParseMatcherKind(matcher);
  ParsePrecisionChoice(precision);
  ParseVerificationMethod(verification, {VerificationMethod::kColmap, VerificationMethod::kOurs, VerificationMethod::kNone});
  ParseMapperKind(mapper);
  SG_CHECK(conf == "sift", "sfm: unknown extractor '", conf, "' (sift)");
  SG_CHECK(max_keypoints >= 16, "sfm: --max-keypoints must be >= 16, got ", max_keypoints);
  SG_CHECK(resize_max >= -1, "sfm: --resize-max must be >= 0 (or -1: the extractor's default), got ", resize_max);
  SG_CHECK(sift_contrast_threshold == -1 || sift_contrast_threshold > 0,
           "sfm: --sift-contrast-threshold must be > 0 (or -1: the extractor's default), got ", sift_contrast_threshold);
  SG_CHECK(ratio >= 0 && ratio <= 1, "sfm: the nn ratio must be in [0, 1], got ", ratio);
  SG_CHECK(parallel_pairs >= 1 && parallel_pairs <= kMaxParallelPairs, "sfm: --parallel-pairs must be in [1, ",
           kMaxParallelPairs, "], got ", parallel_pairs);
  ParseCameraMode(camera_mode);
  SG_CHECK(import_batch_size >= 1, "sfm: import batch size must be >= 1");
  if (refine) refinement.Check();
  colmap_verification.Check();
  SG_CHECK(refined_max_error >= 0, "sfm: --refined-max-error must be >= 0 (0: off), got ", refined_max_error);
}

SfmResult RunSfm(const SfmOptions& o) {
  o.Check();
  const fs::path ws = o.out;
  fs::create_directories(ws);
  const std::string features_path = (ws / "features.h5").string();
  const std::string matches_path = (ws / "matches.h5").string();
  const std::string pairs_path = (ws / "pairs.txt").string();
  const std::string database_path = (ws / "database.db").string();
  const fs::path sparse = ws / "sparse";
  ColmapRunnerOptions runner_options;
  runner_options.binary = o.colmap;
  runner_options.log_path = (ws / "colmap.log").string();
  runner_options.echo = o.echo_colmap;
  // Found before any work, so a missing binary fails in a second.
  const ColmapRunner colmap(runner_options);

  // Inputs parsed before any work, so their errors come in a second.
  const std::map<std::string, Camera> intrinsics =
      o.intrinsics.empty() ? std::map<std::string, Camera>{} : ReadIntrinsicsList(o.intrinsics);
  const std::vector<std::string> images = ListImages(o.images);
  SG_CHECK(!images.empty(), o.images, ": no images found");
  SfmResult result;
  result.num_images = images.size();
  const bool reverify = o.refine && o.refined_max_error > 0 && o.verification != "none";
  StageRunner stages("sfm", kNumStages + (o.refine ? 1 : 0) + (reverify ? 1 : 0));
  const std::string refined_path = (ws / "features_refined.h5").string();

  stages.Run("features", [&] { return AllImagesExtracted(features_path, images); }, [&] {
    ExtractOptions e;
    e.images = o.images;
    e.conf = o.conf;
    e.max_keypoints = o.max_keypoints;
    e.sift_contrast_threshold = o.sift_contrast_threshold;
    e.resize_max = o.resize_max;
    e.out = features_path;
    const size_t n = RunExtract(e).images_in_output;
    return std::to_string(n) + " images with " + o.conf + " features";
  });

  stages.Run("pairs", [&] { return fs::exists(pairs_path); }, [&] {
    std::vector<ImagePair> pairs;
    if (!o.pairs.empty()) {
      pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
      std::set<std::string> known(images.begin(), images.end());
      for (const auto& [a, b] : pairs) {
        for (const std::string* name : {&a, &b}) {
          SG_CHECK(known.count(*name), o.pairs, ": pair ", a, " ", b, " names ", *name, ", which is not in ", o.images);
        }
      }
    } else if (o.pairs_from == "retrieval") {
      const FeatureFileReader features(features_path);
      RetrievalOptions retrieval;
      retrieval.num_matched = o.num_matched;
      pairs = CleanPairs(RetrievalPairs(BuildVladIndex(features, images, VladOptions{}), images, images, retrieval),
                         nullptr);
    } else if (o.pairs_from == "sequential") {
      SequentialPairsOptions s;
      s.overlap = o.num_matched;
      pairs = SequentialPairs(images, s);
      if (o.loop_closure > 0) {
        RetrievalOptions retrieval;
        retrieval.num_matched = o.loop_closure;
        const FeatureFileReader features(features_path);
        pairs = MergePairs({pairs, RetrievalPairs(BuildVladIndex(features, images, VladOptions{}), images, images, retrieval)});
      }
    } else {
      pairs = ExhaustivePairs(images);
    }
    WritePairsFile(pairs_path, pairs);
    return std::to_string(pairs.size()) + " pairs (" + (o.pairs.empty() ? o.pairs_from : o.pairs) + ")";
  });
  const std::vector<ImagePair> pairs = ReadPairsFile(pairs_path);

  stages.Run("matches", nullptr, [&] {
    MatchOptions m;
    m.pairs = pairs_path;
    m.features = features_path;
    m.matcher = o.matcher;
    m.weights = o.weights;
    m.precision = o.precision;
    m.keypoint_budget = o.keypoint_budget;
    m.keypoint_selection = o.keypoint_selection;
    m.candidate_min_similarity = o.candidate_min_similarity;
    m.candidate_nn_ratio = o.candidate_nn_ratio;
    m.parallel_pairs = o.parallel_pairs;
    m.ratio = o.matcher == "nn" ? o.ratio : 0.0;
    m.out = matches_path;
    const size_t n = RunMatch(m).pairs_in_output;
    return std::to_string(n) + " pairs matched with " + o.matcher;
  });

  stages.RunMarked("database", Marker(ws, "database"), [&] {
    ColmapDatabase database(database_path);
    ImportOptions import;
    import.camera_mode = ParseCameraMode(o.camera_mode);
    import.intrinsics = intrinsics;
    import.image_dir = o.images;
    import.matches_as_inliers = o.verification == "none";
    import.batch_size = o.import_batch_size;
    const FeatureFileReader features(features_path);
    const ImportStats a = ImportImages(database, features, images, import);
    size_t batches = 0;
    import.on_batch_committed = [&](size_t) { MaybeAbortImportForTest(++batches); };
    const ImportStats b = ImportMatches(database, matches_path, pairs, import);
    return std::to_string(a.images_added) + " images (" + std::to_string(a.cameras_added) + " cameras, " +
           std::to_string(a.cameras_from_exif) + " with an EXIF focal length), " +
           std::to_string(b.pairs_written) + " pairs, " + std::to_string(b.matches_written) + " matches";
  });

  // The workspace's verification; after refinement again, at the refined precision.
  auto verify = [&](bool after_refinement) {
    VerifyOptions v;
    v.database = database_path;
    v.pairs_file = pairs_path;
    v.method = o.verification;
    v.thresholds = o.colmap_verification;
    if (after_refinement) {
      v.thresholds.max_error = o.refined_max_error;
      v.thresholds.max_num_trials = std::min(v.thresholds.max_num_trials, kRefinedMaxNumTrials);
      v.keep_previous_below_share = kRefinedKeepFirstBelowShare;
    }
    v.use_essential = !o.intrinsics.empty();
    v.replace_existing = after_refinement;
    return RunVerify(v, &colmap);
  };
  stages.RunMarked("verification", Marker(ws, "verification"), [&] {
    const VerifySummary summary = verify(/*after_refinement=*/false);
    return std::to_string(summary.verified) + " of " + std::to_string(pairs.size()) + " pairs verified (" +
           o.verification + "), " + std::to_string(summary.inliers) + " inlier matches";
  });

  // match -> verify -> refine -> mapper: tracks of verified matches only.
  if (o.refine) {
    stages.Run("refine", [&] { return fs::exists(refined_path); }, [&] {
      RefineOptions r;
      r.features = features_path;
      r.database = database_path;  // the verified inliers form the tracks; refined keypoints go back into it
      r.images = o.images;
      r.out = refined_path;
      r.refinement = o.refinement;
      const RefineSummary s = RunRefine(r);
      std::ostringstream line;
      line << s.refinement.num_moved << " of " << s.refinement.num_observations << " observations in "
           << s.tracks.num_tracks << " tracks moved, median shift " << s.refinement.median_shift_px << " px";
      return line.str();
    });
  }
  if (reverify) {
    stages.RunMarked("re-verification", Marker(ws, "reverification"), [&] {
      const VerifySummary summary = verify(/*after_refinement=*/true);
      std::ostringstream line;
      line << summary.verified << " of " << pairs.size() << " pairs verified again on the refined keypoints at "
           << o.refined_max_error << " px (" << summary.kept_previous << " kept their first geometry), "
           << summary.inliers << " inlier matches";
      return line.str();
    });
  }

  stages.Run("mapper", [&] { return IsModelDir((sparse / "0").string()); }, [&] {
    ReconstructOptions r;
    r.database = database_path;
    r.images = o.images;
    r.out = sparse.string();
    r.mapper = o.mapper;
    r.refine_intrinsics = o.refine_intrinsics;
    RunReconstruct(r, colmap);
    return "models written to " + sparse.string();
  });

  nlohmann::json models = nlohmann::json::array();
  const ReconstructSummary reconstruction = ReadReconstructSummary(sparse.string());
  for (const ReconstructedModel& model : reconstruction.models) {
    const ModelStatistics& s = model.statistics;
    models.push_back({{"path", model.path},
                      {"registered_images", s.num_registered_images},
                      {"points3D", s.num_points3D},
                      {"observations", s.num_observations},
                      {"mean_track_length", s.mean_track_length},
                      {"mean_reprojection_error_px", s.mean_reprojection_error}});
  }
  result.num_models = reconstruction.models.size();
  if (reconstruction.best >= 0) {
    result.best = reconstruction.models[reconstruction.best].statistics;
    result.best_model_dir = reconstruction.models[reconstruction.best].path;
  }
  result.seconds = stages.TotalSeconds();
  nlohmann::json summary = {{"images", images.size()},
                            {"pairs", pairs.size()},
                            {"matcher", o.matcher},
                            {"conf", o.conf},
                            {"verification", o.verification},
                            {"colmap_version", colmap.Version().ToString()},
                            {"stages", stages.ToJson()},
                            {"models", models},
                            {"best_model", result.best_model_dir},
                            {"images_dir", fs::absolute(o.images).lexically_normal().string()},
                            {"sceneglue_version", SCENEGLUE_VERSION}};
  if (!CommandLine().empty()) summary["command"] = CommandLine();
  const std::string text = summary.dump(2) + "\n";
  WriteTextFileAtomically((ws / "summary.json").string(), text);
  stages.PrintSummary();
  std::cout << "  best model " << result.best_model_dir << ": " << result.best.num_registered_images << "/"
            << images.size() << " images registered, " << result.best.num_points3D << " points, track length "
            << FormatFixed(result.best.mean_track_length, 2) << ", reprojection error "
            << FormatFixed(result.best.mean_reprojection_error, 3) << " px\n";
  if (o.report) {
    ReportOptions report;
    report.workspace = ws.string();
    WriteReportAfterRun(report);
  }
  return result;
}

}  // namespace sceneglue
