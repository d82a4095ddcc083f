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

#include "colmap_bridge/database.h"
#include "colmap_bridge/database_import.h"
#include "colmap_bridge/geometric_verification.h"
#include "features/feature_file.h"
#include "features/image_list.h"
#include "pairs/pair_file.h"
#include "pairs/pair_generation.h"
#include "pairs/vlad_retrieval.h"
#include "pipelines/extract.h"
#include "pipelines/match.h"
#include "pipelines/option_vocabulary.h"
#include "pipelines/pairs.h"
#include "pipelines/reconstruct.h"
#include "pipelines/refine.h"
#include "pipelines/report.h"
#include "pipelines/verify.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "sceneglue/version.h"
#include "util/command_line.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/option_table.h"
#include "util/progress.h"
#include "util/stage_runner.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

constexpr int kNumStages = 6;

// Markers of finished stages whose output cannot tell by itself.
std::string Marker(const fs::path& ws, const std::string& stage) {
  return (ws / ".stages" / (stage + ".done")).string();
}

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

// The files of a workspace.
struct SfmWorkspace {
  explicit SfmWorkspace(const fs::path& root)
      : root(root),
        features((root / "features.h5").string()),
        refined_features((root / "features_refined.h5").string()),
        matches((root / "matches.h5").string()),
        pairs((root / "pairs.txt").string()),
        database((root / "database.db").string()),
        sparse(root / "sparse") {}
  fs::path root;
  std::string features, refined_features, matches, pairs, database;
  fs::path sparse;
};

std::string ExtractStep(const SfmOptions& o, const SfmWorkspace& ws) {
  ExtractOptions e = o.extract;
  e.images = o.images;
  e.out = ws.features;
  const size_t n = RunExtract(e).images_in_output;
  return std::to_string(n) + " images with " + NameOf(e.conf) + " features";
}

// The given pair file (its names checked against the images) or RunPairs's.
std::string PairsStep(const SfmOptions& o, const SfmWorkspace& ws, const std::vector<std::string>& images) {
  std::vector<ImagePair> pairs;
  if (!o.pairs.empty()) {
    pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
    const std::set<std::string> known(images.begin(), images.end());
    for (const auto& [a, b] : pairs) {
      for (const std::string* name : {&a, &b}) {
        SG_CHECK(known.count(*name), o.pairs, ": pair ", a, " ", b, " names ", *name, ", which is not in ", o.images);
      }
    }
  } else {
    PairsOptions p;
    p.method = o.pairs_from;
    p.images = o.images;
    p.features = ws.features;  // retrieval and loop closure: VLAD over the SIFT
    p.num_matched = o.num_matched;
    p.loop_closure = o.loop_closure;
    p.out = ws.pairs;
    pairs = CleanPairs(RunPairs(p), nullptr);
  }
  WritePairsFile(ws.pairs, pairs);
  return std::to_string(pairs.size()) + " pairs (" + (o.pairs.empty() ? NameOf(o.pairs_from) : o.pairs) + ")";
}

std::string MatchStep(const SfmOptions& o, const SfmWorkspace& ws) {
  MatchOptions m = o.match;
  m.pairs = ws.pairs;
  m.features = ws.features;
  m.out = ws.matches;
  const size_t n = RunMatch(m).pairs_in_output;
  return std::to_string(n) + " pairs matched with " + NameOf(m.matcher);
}

std::string DatabaseStep(const SfmOptions& o, const SfmWorkspace& ws, const std::vector<std::string>& images,
                         const std::vector<ImagePair>& pairs, const std::map<std::string, Camera>& intrinsics) {
  ColmapDatabase database(ws.database);
  ImportOptions import;
  import.camera_mode = o.camera_mode;
  import.intrinsics = intrinsics;
  import.image_dir = o.images;
  import.matches_as_inliers = o.verification == VerificationMethod::kNone;
  import.batch_size = o.import_batch_size;
  const FeatureFileReader features(ws.features);
  const ImportStats a = ImportImages(database, features, images, import);
  size_t batches = 0;
  import.on_batch_committed = [&](size_t) { MaybeAbortImportForTest(++batches);
};
const ImportStats b = ImportMatches(database, ws.matches, pairs, import);
return std::to_string(a.images_added) + " images (" + std::to_string(a.cameras_added) + " cameras, " +
       std::to_string(a.cameras_from_exif) + " with an EXIF focal length), " + std::to_string(b.pairs_written) +
       " pairs, " + std::to_string(b.matches_written) + " matches";
}  // namespace

// The workspace's verification; after refinement again, at the refined precision.
VerifySummary Verify(const SfmOptions& o, const SfmWorkspace& ws, const ColmapRunner& colmap, bool after_refinement) {
  VerifyOptions v;
  v.database = ws.database;
  v.pairs_file = ws.pairs;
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
}

// match -> verify -> refine -> mapper: tracks of verified matches only.
std::string RefineStep(const SfmOptions& o, const SfmWorkspace& ws) {
  RefineOptions r;
  r.features = ws.features;
  r.database = ws.database;  // the verified inliers form the tracks; refined keypoints go back into it
  r.images = o.images;
  r.out = ws.refined_features;
  r.refinement = o.refinement;
  const RefineSummary s = RunRefine(r);
  std::ostringstream line;
  line << s.refinement.num_moved << " of " << s.refinement.num_observations << " observations in "
       << s.tracks.num_tracks << " tracks moved, median shift " << s.refinement.median_shift_px << " px";
  return line.str();
}

std::string MapperStep(const SfmOptions& o, const SfmWorkspace& ws, const ColmapRunner& colmap) {
  ReconstructOptions r;
  r.database = ws.database;
  r.images = o.images;
  r.out = ws.sparse.string();
  r.mapper = o.mapper;
  r.refine_intrinsics = o.refine_intrinsics;
  RunReconstruct(r, colmap);
  return "models written to " + ws.sparse.string();
}

// WS/summary.json (the models, the stages) and the result.
SfmResult Summarize(const SfmOptions& o, const SfmWorkspace& ws, size_t num_images, size_t num_pairs,
                    const StageRunner& stages, const ColmapRunner& colmap) {
  SfmResult result;
  result.num_images = num_images;
  nlohmann::json models = nlohmann::json::array();
  const ReconstructSummary reconstruction = ReadReconstructSummary(ws.sparse.string());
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
  nlohmann::json summary = {{"images", num_images},
                            {"pairs", num_pairs},
                            {"matcher", NameOf(o.match.matcher)},
                            {"conf", NameOf(o.extract.conf)},
                            {"verification", NameOf(o.verification)},
                            {"colmap_version", colmap.Version().ToString()},
                            {"stages", stages.ToJson()},
                            {"models", models},
                            {"best_model", result.best_model_dir},
                            {"images_dir", fs::absolute(o.images).lexically_normal().string()},
                            {"sceneglue_version", SCENEGLUE_VERSION}};
  if (!CommandLine().empty()) summary["command"] = CommandLine();
  WriteTextFileAtomically((ws.root / "summary.json").string(), summary.dump(2) + "\n");
  return result;
}

}  // namespace sceneglue

ExtractOptions SfmExtractDefaults() {
  ExtractOptions e;
  e.max_keypoints = kSfmMaxKeypoints;
  e.sift_contrast_threshold = kSfmSiftContrastThreshold;
  return e;
}

MatchOptions SfmMatchDefaults() {
  MatchOptions m;
  m.UseAdaptiveKeypoints();
  m.keypoint_budget = kSfmKeypointBudget;
  m.ratio = 0.8;  // nn only (COLMAP's SIFT matching ratio); SceneGlue ignores it
  return m;
}

void SfmOptions::Check() const {
  SG_CHECK(fs::is_directory(images), "sfm: image folder ", images, " does not exist");
  SG_CHECK(!out.empty(), "sfm: --out is required");
  SG_CHECK(pairs.empty() || fs::exists(pairs), "sfm: pair file ", pairs, " does not exist");
  const std::vector<PairMethod>& methods = ImagePairMethods();
  SG_CHECK(std::count(methods.begin(), methods.end(), pairs_from), "sfm: --pairs-from ", NameOf(pairs_from),
           " is not one of ", JoinChoices(PairMethodNames(methods), " | "));
  SG_CHECK(num_matched >= 1, "sfm: --num-matched must be >= 1");
  SG_CHECK(loop_closure >= 0, "sfm: --loop-closure must be >= 0");
  SG_CHECK(verification != VerificationMethod::kAuto && verification != VerificationMethod::kPoses,
           "sfm: --verification must be colmap, ours or none, got ", NameOf(verification));
  SG_CHECK(extract.conf == ExtractorConf::kSift, "sfm: unknown extractor '", NameOf(extract.conf), "' (sift)");
  SG_CHECK(extract.max_keypoints >= 16, "sfm: --max-keypoints must be >= 16, got ", extract.max_keypoints);
  ExtractOptions e = extract;
  e.images = images, e.out = out;
  e.Check();
  MatchOptions m = match;
  m.pairs = m.features = m.out = out;
  m.Check();
  SG_CHECK(import_batch_size >= 1, "sfm: import batch size must be >= 1");
  if (refine) refinement.Check();
  colmap_verification.Check();
  SG_CHECK(refined_max_error >= 0, "sfm: --refined-max-error must be >= 0 (0: off), got ", refined_max_error);
}

SfmResult RunSfm(const SfmOptions& o) {
  o.Check();
  const SfmWorkspace ws(o.out);
  fs::create_directories(ws.root);
  ColmapRunnerOptions runner_options;
  runner_options.binary = o.colmap;
  runner_options.log_path = (ws.root / "colmap.log").string();
  runner_options.echo = o.echo_colmap;
  const ColmapRunner colmap(runner_options);  // found before any work: a missing binary fails in a second
  // Inputs parsed before any work, so their errors come in a second.
  const std::map<std::string, Camera> intrinsics =
      o.intrinsics.empty() ? std::map<std::string, Camera>{} : ReadIntrinsicsList(o.intrinsics);
  const std::vector<std::string> images = ListImages(o.images);
  SG_CHECK(!images.empty(), o.images, ": no images found");
  const bool reverify = o.refine && o.refined_max_error > 0 && o.verification != VerificationMethod::kNone;
  StageRunner stages("sfm", kNumStages + (o.refine ? 1 : 0) + (reverify ? 1 : 0));

  stages.Run(
      "features", [&] { return AllImagesExtracted(ws.features, images); }, [&] { return ExtractStep(o, ws); });
  stages.Run(
      "pairs", [&] { return fs::exists(ws.pairs); }, [&] { return PairsStep(o, ws, images); });
  const std::vector<ImagePair> pairs = ReadPairsFile(ws.pairs);
  stages.Run("matches", nullptr, [&] { return MatchStep(o, ws); });
  stages.RunMarked("database", Marker(ws.root, "database"),
                   [&] { return DatabaseStep(o, ws, images, pairs, intrinsics); });
  stages.RunMarked("verification", Marker(ws.root, "verification"), [&] {
    const VerifySummary summary = Verify(o, ws, colmap, /*after_refinement=*/false);
    return std::to_string(summary.verified) + " of " + std::to_string(pairs.size()) + " pairs verified (" +
           NameOf(o.verification) + "), " + std::to_string(summary.inliers) + " inlier matches";
  });
  if (o.refine) {
    stages.Run(
        "refine", [&] { return fs::exists(ws.refined_features); }, [&] { return RefineStep(o, ws); });
  }
  if (reverify) {
    stages.RunMarked("re-verification", Marker(ws.root, "reverification"), [&] {
      const VerifySummary summary = Verify(o, ws, colmap, /*after_refinement=*/true);
      std::ostringstream line;
      line << summary.verified << " of " << pairs.size() << " pairs verified again on the refined keypoints at "
           << o.refined_max_error << " px (" << summary.kept_previous << " kept their first geometry), "
           << summary.inliers << " inlier matches";
      return line.str();
    });
  }
  stages.Run(
      "mapper", [&] { return IsModelDir((ws.sparse / "0").string()); }, [&] { return MapperStep(o, ws, colmap); });

  const SfmResult result = Summarize(o, ws, images.size(), pairs.size(), stages, colmap);
  stages.PrintSummary();
  std::cout << "  best model " << result.best_model_dir << ": " << result.best.num_registered_images << "/"
            << images.size() << " images registered, " << result.best.num_points3D << " points, track length "
            << FormatFixed(result.best.mean_track_length, 2) << ", reprojection error "
            << FormatFixed(result.best.mean_reprojection_error, 3) << " px\n";
  if (o.report) {
    ReportOptions report;
    report.workspace = ws.root.string();
    WriteReportAfterRun(report);
  }
  return result;
}

}  // namespace sceneglue
