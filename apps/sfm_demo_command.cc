// `sceneglue demo`: the main job end to end on an embedded synthetic scene:
// render views with known poses, then extract -> pairs -> match -> COLMAP
// database -> verification -> mapper, align the model to the GT and report
// camera errors.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/pipeline_steps.h"
#include "apps/sfm_pipeline.h"
#include "colmap_bridge/intrinsics_list.h"
#include "features/feature_file.h"
#include "localization/localization_eval.h"
#include "localization/query_localizer.h"
#include "matcher/match_file.h"
#include "pairs/pair_generation.h"
#include "colmap_bridge/model_io.h"
#include "eval/model_alignment.h"
#include "synthetic/synthetic_dataset.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

struct SfmDemoOptions {
  std::string out = "sceneglue_demo";
  int num_images = 12;
  int num_queries = 4;
  uint64_t seed = 1;
  std::string matcher = "sceneglue";
  int max_keypoints = 2048;
  std::string colmap;
};

void RunSfmDemo(const SfmDemoOptions& o) {
  const fs::path root = o.out;
  std::cout << "demo: rendering " << o.num_images << " views of a synthetic scene into " << (root / "scene") << "\n";
  SyntheticDatasetOptions data;
  data.num_images = o.num_images;
  data.num_queries = o.num_queries;
  data.seed = o.seed;
  const SyntheticDataset dataset = WriteSyntheticDataset(data, (root / "scene").string());

  SfmOptions sfm;
  sfm.images = dataset.mapping_dir;
  sfm.out = (root / "sfm").string();
  sfm.matcher = o.matcher;
  sfm.max_keypoints = o.max_keypoints;
  sfm.camera_mode = "single";
  sfm.intrinsics = (root / "scene" / "mapping_intrinsics.txt").string();
  sfm.refine_intrinsics = false;  // the rendered cameras' intrinsics are exact
  sfm.colmap = o.colmap;
  const SfmResult result = RunSfm(sfm);
  SG_CHECK(!result.best_model_dir.empty(), "demo: COLMAP reconstructed no model");

  const Reconstruction model = ReadModel(result.best_model_dir);
  const ModelAlignment alignment = AlignModelToGroundTruth(model, dataset.mapping_poses);
  // Localization of the held-out query views against the model, evaluated in the GT frame.
  std::vector<double> recall;
  const std::vector<PoseThreshold> thresholds = ParsePoseThresholds("aachen");
  if (o.num_queries > 0) {
    std::cout << "demo: localizing " << o.num_queries << " held-out query views\n";
    const fs::path ws = root / "sfm";
    const std::string list = (ws / "queries.txt").string();
    std::string names;
    for (const std::string& q : dataset.query_names) names += q + "\n";
    WriteTextFileAtomically(list, names);
    ExtractOptions e;
    e.images = dataset.root;
    e.image_list = list;
    e.max_keypoints = o.max_keypoints;
    e.out = (ws / "query_features.h5").string();
    ExtractFeatures(e);
    const std::string pairs = (ws / "pairs_query.txt").string();
    WritePairsFile(pairs, ExhaustivePairs(dataset.query_names, dataset.mapping_names));
    MatchOptions m;
    m.pairs = pairs;
    m.features = e.out;
    m.features_ref = (ws / "features.h5").string();
    m.matcher = o.matcher;
    m.ratio = o.matcher == "nn" ? 0.8 : 0.0;
    m.out = (ws / "matches_query.h5").string();
    MatchPairs(m);
    const FeatureFileReader query_features(e.out);
    const H5File matches(m.out, H5Mode::kReadOnly);
    const QueryLocalizer localizer(model, LocalizerOptions{});
    std::map<std::string, Rigid3d> estimated;
    for (const std::string& q : dataset.query_names) {
      const ImageFeatures f = query_features.Read(q);
      std::vector<RetrievedMatches> retrieved;
      for (const std::string& db : dataset.mapping_names) {
        const ModelImage* image = model.FindImageByName(db);
        if (image == nullptr) continue;  // not registered: nothing to localize against
        if (auto pm = ReadPairMatches(matches, q, db, f.Size(), image->points2D.size())) {
          retrieved.push_back({db, std::move(*pm)});
        }
      }
      const QueryLocalization r = localizer.Localize(dataset.camera, f, retrieved);
      if (r.success) estimated[q] = alignment.gt_from_model.TransformPose(r.cam_from_world);
    }
    recall = EvaluateLocalization(estimated, dataset.query_poses, thresholds).all.recall;
  }
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "demo result (" << o.matcher << "):\n"
            << "  registered images  " << model.images.size() << "/" << o.num_images << "\n"
            << "  3D points          " << model.points3D.size() << "\n"
            << "  camera position    median " << alignment.median_position_error << " m, max "
            << alignment.max_position_error << " m (" << std::setprecision(2)
            << 100.0 * alignment.max_position_error / dataset.extent << "% of the " << std::setprecision(1)
            << dataset.extent << " m scene)\n"
            << std::setprecision(3) << "  camera rotation    median " << alignment.median_rotation_error_deg
            << " deg, max " << alignment.max_rotation_error_deg << " deg\n"
            << "  wall time          " << std::setprecision(1) << result.seconds << " s (SfM)\n";
  if (!recall.empty()) {
    std::cout << "  query localization recall (Aachen thresholds) of " << o.num_queries << " held-out views:";
    for (size_t i = 0; i < thresholds.size(); ++i) {
      std::cout << std::defaultfloat << std::setprecision(3) << "  " << thresholds[i].position_m << " m, "
                << thresholds[i].rotation_deg << " deg: " << std::fixed << std::setprecision(0) << 100.0 * recall[i]
                << "%";
    }
    std::cout << "\n";
  }
  nlohmann::json report = {{"registered_images", model.images.size()},
                           {"images", o.num_images},
                           {"points3D", model.points3D.size()},
                           {"median_position_error_m", alignment.median_position_error},
                           {"max_position_error_m", alignment.max_position_error},
                           {"scene_extent_m", dataset.extent},
                           {"median_rotation_error_deg", alignment.median_rotation_error_deg},
                           {"max_rotation_error_deg", alignment.max_rotation_error_deg},
                           {"matcher", o.matcher},
                           {"seconds", result.seconds},
                           {"query_recall_aachen", recall}};
  const std::string text = report.dump(2) + "\n";
  WriteTextFileAtomically((root / "demo_report.json").string(), text);
}

}  // namespace

void RegisterDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Full pipeline on an embedded synthetic scene: render, SfM with COLMAP, "
                                         "compare with the true cameras");
  auto o = std::make_shared<SfmDemoOptions>();
  cmd->add_option("--out", o->out, "Output folder (reruns resume)")->capture_default_str();
  cmd->add_option("--num-images", o->num_images, "Rendered views")->check(CLI::Range(3, 200))->capture_default_str();
  cmd->add_option("--num-queries", o->num_queries, "Held-out query views to localize")->check(CLI::Range(0, 100))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Scene seed")->capture_default_str();
  cmd->add_option("--matcher", o->matcher, "sceneglue | nn")->check(CLI::IsMember({"sceneglue", "nn"}))->capture_default_str();
  cmd->add_option("--max-keypoints", o->max_keypoints, "SIFT keypoints per image")->check(CLI::Range(64, 16384))->capture_default_str();
  cmd->add_option("--colmap", o->colmap, "COLMAP binary (default: colmap in PATH)");
  cmd->callback([o] { RunSfmDemo(*o); });
}

}  // namespace sceneglue
