// `sceneglue localize` (HLoc's localize_sfm) and `sceneglue eval localization`.
#include "pipelines/localize.h"
#include "features/sift_extractor.h"
#include "pipelines/option_vocabulary.h"
#include "pipelines/query_refinement.h"

#include <glob.h>
#include <atomic>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include "eval/model_alignment.h"
#include "features/feature_cache.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "localization/localization_eval.h"
#include "localization/query_localizer.h"
#include "pairs/pair_file.h"
#include "pipelines/match.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/parallel_for.h"
#include "util/progress.h"

namespace sceneglue {
namespace {

// The paths a (shell-style) glob names; the pattern itself when nothing matches.
std::vector<std::string> ExpandGlob(const std::string& pattern) {
  glob_t result{};
  std::vector<std::string> paths;
  if (::glob(pattern.c_str(), 0, nullptr, &result) == 0) {
    for (size_t i = 0; i < result.gl_pathc; ++i) paths.emplace_back(result.gl_pathv[i]);
  }
  globfree(&result);
  if (paths.empty()) paths.push_back(pattern);
  return paths;
}

std::string OutputName(const std::string& name, PoseNameFormat format) {
  if (format == PoseNameFormat::kFull) return name;
  const size_t slash = name.rfind('/');
  if (format == PoseNameFormat::kBasename || slash == std::string::npos)
    return slash == std::string::npos ? name : name.substr(slash + 1);
  const size_t parent = name.rfind('/', slash - 1);
  return parent == std::string::npos ? name : name.substr(parent + 1);  // "camera/basename"
}

struct QueryJob {
  std::string name;
  Camera camera;
  ImageFeatures features;
  std::vector<RetrievedMatches> retrieved;
  QueryLocalization result;
  double seconds = 0;
};

}  // namespace

void LocalizeOptions::Check() const {
  SG_CHECK(
      !reference.empty() && !queries.empty() && !pairs.empty() && !features.empty() && !matches.empty() && !out.empty(),
      "localize: --reference, --queries, --pairs, --features, --matches and --out are required");
  SG_CHECK(threshold > 0, "localize: --threshold must be > 0, got ", threshold);
  SG_CHECK(threads >= 0, "localize: --threads must be >= 0 (0: all cores)");
  SG_CHECK(!refine || !images.empty(), "localize: --refine needs --images (the root of the query and reference names)");
  if (refine) refinement.Check();
}

LocalizeSummary RunLocalize(const LocalizeOptions& o) {
  o.Check();
  LocalizeSummary summary;
  CheckOutputIsNotAnInput(
      "--out", o.out,
      {{"--features", o.features}, {"--matches", o.matches}, {"--pairs", o.pairs}, {"--features-ref", o.features_ref}});
  for (const std::string& list : ExpandGlob(o.queries)) CheckOutputIsNotAnInput("--out", o.out, {{"--queries", list}});
  std::cout << "[1/" << (o.refine ? 4 : 3) << "] reading the reference model, queries, pairs, features and matches\n";
  const Reconstruction reference = ReadModel(o.reference);
  std::map<std::string, Camera> cameras = ReadIntrinsicsLists(ExpandGlob(o.queries));
  std::map<std::string, std::vector<std::string>> retrieval;
  for (const auto& [q, db] : ReadPairsFile(o.pairs)) {
    SG_CHECK(cameras.count(q), o.pairs, ": query ", q, " (pair ", q, " ", db, ") is not in the query list ", o.queries);
    retrieval[q].push_back(db);
  }
  const FeatureFileReader query_features(o.features);
  const H5File matches_file(o.matches, H5Mode::kReadOnly);
  LocalizerOptions options;
  options.pose.max_error_px = o.threshold;
  options.covisibility_clustering = o.covisibility_clustering;
  const QueryLocalizer localizer(reference, options);

  std::vector<QueryJob> jobs;
  for (const auto& [name, camera] : cameras) {
    QueryJob job;
    job.name = name;
    job.camera = camera;
    job.features = query_features.Read(name);
    // Intrinsics must describe the image the keypoints live in, with a positive focal length.
    SG_CHECK(camera.width == static_cast<uint64_t>(job.features.width) &&
                 camera.height == static_cast<uint64_t>(job.features.height),
             o.queries, ": query ", name, " has intrinsics for ", camera.width, "x", camera.height, " but ", o.features,
             " says the image is ", job.features.width, "x", job.features.height);
    const std::string model = camera.Model().name;
    const bool two_focals = model == "PINHOLE" || model == "OPENCV";
    SG_CHECK(
        CameraModelSupportsProjection(camera.model_id) && camera.params[0] > 0 && (!two_focals || camera.params[1] > 0),
        o.queries, ": query ", name, ": camera ", camera.Model().name,
        " needs positive focal lengths and a supported model, got ", camera.params[0]);
    const auto it = retrieval.find(name);
    if (it != retrieval.end()) {
      for (const std::string& db : it->second) {
        const ModelImage* reference_image = localizer.FindImage(db);
        SG_CHECK(reference_image, o.pairs, ": pair ", name, " ", db, ": ", db, " is not in the reference model ",
                 o.reference);
        // The reference image's keypoints are its model points2D (the features it was built from).
        auto m = ReadPairMatches(matches_file, name, db, job.features.Size(), reference_image->points2D.size());
        SG_CHECK(m, o.matches, ": no matches for pair ", name, " ", db);
        job.retrieved.push_back({db, std::move(*m)});
      }
    }
    jobs.push_back(std::move(job));
  }

  const int num_stages = o.refine ? 4 : 3;
  int stage = 2;
  if (o.refine) {
    std::cout << "[2/4] refining the query keypoints against the reference observations they match\n";
    const FeatureFileReader reference_features(o.features_ref.empty() ? o.features : o.features_ref);
    // Queries share reference images: each is read once while it stays among the most recent ones.
    FeatureCache shape_cache(
        [&](const std::string& name) {
          return reference_features.Has(name) ? reference_features.Read(name) : ImageFeatures{};
        },
        kFeatureCacheImages);
    std::map<std::string, cv::Mat> gray_cache;
    ProgressReporter refine_progress("refine", jobs.size(), "queries");
    for (QueryJob& job : jobs) {
      std::vector<ReferenceView> views;
      std::vector<std::shared_ptr<const ImageFeatures>> shapes;  // the references' scales and orientations
      for (const RetrievedMatches& retrieved : job.retrieved) {
        const std::string& name = retrieved.reference_name;
        ReferenceView view;
        view.image = localizer.FindImage(name);
        if (!gray_cache.count(name)) {
          if (gray_cache.size() >= kFeatureCacheImages) gray_cache.clear();
          gray_cache[name] = ReadGrayImage((o.images_ref.empty() ? o.images : o.images_ref) + "/" + name);
        }
        view.gray = gray_cache.at(name);
        shapes.push_back(shape_cache.Get(name));
        if (shapes.back()->Size() > 0) view.features = shapes.back().get();
        views.push_back(std::move(view));
      }
      const cv::Mat query_gray = ReadGrayImage(o.images + "/" + job.name);
      SG_CHECK(query_gray.cols == job.features.width && query_gray.rows == job.features.height, o.images, "/", job.name,
               " is ", query_gray.cols, "x", query_gray.rows, " but ", o.features, " says ", job.features.width, "x",
               job.features.height);
      try {
        summary.refined_keypoints +=
            RefineQueryKeypoints(query_gray, job.features, job.retrieved, views, o.refinement).num_moved;
      } catch (const Error& e) {
        SG_THROW("query ", job.name, ": ", e.what());
      }
      refine_progress.Advance();
    }
    refine_progress.Finish();
    std::cout << "    " << summary.refined_keypoints << " query keypoints moved\n";
    ++stage;
  }
  std::cout << "[" << stage << "/" << num_stages << "] localizing " << jobs.size() << " queries (threshold "
            << o.threshold << " px)\n";
  ProgressReporter progress("localize", jobs.size(), "queries");
  std::mutex progress_mutex;
  // A failing query (a malformed match, features that disagree with the
  // model) is an Error naming it, not a crash of the worker thread.
  ParallelFor(jobs.size(), o.threads, [&](size_t i) {
    const auto start = std::chrono::steady_clock::now();
    try {
      jobs[i].result = localizer.Localize(jobs[i].camera, jobs[i].features, jobs[i].retrieved);
    } catch (const Error& e) {
      SG_THROW("query ", jobs[i].name, ": ", e.what());
    }
    jobs[i].seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress.Advance();
  });
  progress.Finish();

  std::cout << "[" << num_stages << "/" << num_stages << "] writing " << o.out << "\n";
  std::vector<std::pair<std::string, Rigid3d>> poses;
  nlohmann::json logs = nlohmann::json::array();
  size_t localized = 0, fallbacks = 0, skipped = 0;
  for (const QueryJob& job : jobs) {
    const QueryLocalization& r = job.result;
    nlohmann::json log = {{"name", job.name},
                          {"retrieved", r.num_retrieved},
                          {"matches", r.num_matches},
                          {"correspondences_2d3d", r.num_correspondences},
                          {"inliers", r.stats.num_inliers},
                          {"ransac_iterations", r.stats.iterations},
                          {"success", r.success},
                          {"seconds", job.seconds}};
    if (o.covisibility_clustering) log["cluster"] = r.cluster, log["clusters"] = r.num_clusters;
    if (r.success) {
      poses.emplace_back(OutputName(job.name, o.names), r.cam_from_world);
      summary.localized_poses[job.name] = r.cam_from_world;
      ++localized;
    } else if (!o.skip_failed && !job.retrieved.empty()) {
      // HLoc's policy: the top retrieved image's pose keeps the submission complete.
      const ModelImage* top = localizer.FindImage(job.retrieved.front().reference_name);
      poses.emplace_back(OutputName(job.name, o.names), top->cam_from_world);
      log["fallback_pose_of"] = top->name;
      std::cerr << "warning: " << job.name << " not localized; using the pose of " << top->name << "\n";
      ++fallbacks;
    } else {
      ++skipped;
      std::cerr << "warning: " << job.name << " not localized; omitted\n";
    }
    logs.push_back(log);
  }
  WritePosesFile(o.out, poses);
  const std::string log_path = o.log.empty() ? o.out + "_logs.json" : o.log;
  const std::string text = logs.dump(1) + "\n";
  WriteTextFileAtomically(log_path, text);
  std::cout << "localized " << localized << " / " << jobs.size() << " queries (" << fallbacks << " given the top "
            << "retrieved pose, " << skipped << " omitted); log " << log_path << "\n";
  summary.queries = jobs.size();
  summary.localized = localized;
  summary.fallbacks = fallbacks;
  summary.skipped = skipped;
  return summary;
}

void EvalLocalizationOptions::Check() const {
  SG_CHECK(!poses.empty(), "eval localization: --poses is required");
  SG_CHECK(gt.empty() != gt_model.empty(), "eval localization: give exactly one of --gt or --gt-model");
}

void RunEvalLocalization(const EvalLocalizationOptions& o) {
  o.Check();
  std::map<std::string, Rigid3d> gt, estimated = ReadPosesFile(o.poses);
  if (!o.gt.empty()) {
    gt = ReadPosesFile(o.gt);
  } else {
    for (const auto& [id, image] : ReadModel(o.gt_model).images) gt[image.name] = image.cam_from_world;
  }
  if (!o.align_model.empty()) {
    // Poses estimated in another model's frame: move them into the GT frame
    // with the similarity aligning that model's cameras to the GT cameras.
    const ModelAlignment alignment = AlignModelToGroundTruth(ReadModel(o.align_model), gt);
    for (auto& [name, pose] : estimated) pose = alignment.gt_from_model.TransformPose(pose);
    // Only the queries count: drop GT entries that are cameras of the aligned model.
    for (const auto& [id, image] : ReadModel(o.align_model).images) {
      if (!estimated.count(image.name)) gt.erase(image.name);
    }
  }
  const LocalizationEvaluation e = EvaluateLocalization(estimated, gt, ParsePoseThresholds(o.thresholds));
  auto print = [&](const LocalizationGroupResult& g) {
    std::cout << std::left << std::setw(16) << (g.prefix.empty() ? "(top level)" : g.prefix) << std::right
              << std::setw(6) << g.num_queries << " queries  recall";
    for (size_t i = 0; i < e.thresholds.size(); ++i) {
      std::cout << "  " << e.thresholds[i].position_m << "m," << e.thresholds[i].rotation_deg << "deg: " << std::fixed
                << std::setprecision(1) << 100.0 * g.recall[i] << "%";
      std::cout.unsetf(std::ios::fixed);
    }
    std::cout << "  median " << std::setprecision(4) << g.median_position_error << " m, " << g.median_rotation_error_deg
              << " deg\n";
  };
  constexpr size_t kMaxQueriesListed = 50;
  for (const auto& [name, pose] : estimated) {
    if (estimated.size() > kMaxQueriesListed) break;
    const auto it = gt.find(name);
    if (it == gt.end()) continue;
    // Micrometres and 1e-4 degrees: leave-one-out errors are a few millimetres.
    std::cout << "  " << std::left << std::setw(28) << name << std::right << std::fixed << std::setprecision(6)
              << " position " << (CameraCenterInWorld(pose) - CameraCenterInWorld(it->second)).norm()
              << std::setprecision(4) << "  rotation " << RotationDifferenceDegrees(pose.rotation, it->second.rotation)
              << " deg\n";
    std::cout.unsetf(std::ios::fixed);
  }
  print(e.all);
  for (const auto& g : e.by_prefix) print(g);
  if (!e.missing.empty()) {
    std::cout << e.missing.size() << " queries missing from " << o.poses << ":";
    for (const std::string& name : e.missing) std::cout << " " << name;
    std::cout << "\n";
  }
}

}  // namespace sceneglue
