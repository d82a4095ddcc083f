// `sceneglue demo`: the main job end to end on an embedded synthetic scene:
// render views with known poses, then extract -> pairs -> match -> COLMAP
// database -> verification -> mapper, align the model to the GT and report
// camera errors.
#include "pipelines/demo.h"
#include "pipelines/option_vocabulary.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include "eval/model_alignment.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "localization/localization_eval.h"
#include "localization/query_localizer.h"
#include "pairs/pair_generation.h"
#include "pipelines/extract.h"
#include "pipelines/localize.h"
#include "pipelines/match.h"
#include "pipelines/report.h"
#include "pipelines/sfm.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "sceneglue/version.h"
#include "synthetic/synthetic_dataset.h"
#include "util/command_line.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// The mapping images through `sfm` (one camera, the rendered intrinsics kept fixed).
SfmResult MapScene(const DemoOptions& o, const SyntheticDataset& dataset, const fs::path& root) {
  SfmOptions sfm;
  sfm.report = false;  // the demo writes one page with its queries (below)
  sfm.images = dataset.mapping_dir;
  sfm.out = (root / "sfm").string();
  sfm.match.matcher = o.matcher;
  sfm.extract.max_keypoints = o.max_keypoints;
  sfm.camera_mode = CameraMode::kSingle;
  sfm.intrinsics = (root / "scene" / "mapping_intrinsics.txt").string();
  sfm.refine_intrinsics = false;  // the rendered cameras' intrinsics are exact
  sfm.colmap = o.colmap;
  const SfmResult result = RunSfm(sfm);
  SG_CHECK(!result.best_model_dir.empty(), "demo: COLMAP reconstructed no model");
  return result;
}

// The held-out query views extracted, matched against every mapping image
// and localized against the registered ones; their poses in the GT frame.
std::map<std::string, Rigid3d> LocalizeQueries(const DemoOptions& o, const SyntheticDataset& dataset,
                                               const SfmResult& result, const Reconstruction& model,
                                               const ModelAlignment& alignment, const fs::path& ws) {
  std::cout << "demo: localizing " << o.num_queries << " held-out query views\n";
  const std::string list = (ws / "queries.txt").string();
  std::string names;
  for (const std::string& q : dataset.query_names) names += q + "\n";
  WriteTextFileAtomically(list, names);
  ExtractOptions e;
  e.images = dataset.root;
  e.image_list = list;
  e.max_keypoints = o.max_keypoints;
  e.out = (ws / "query_features.h5").string();
  RunExtract(e);
  const std::string pairs = (ws / "pairs_query.txt").string();
  WritePairsFile(pairs, ExhaustivePairs(dataset.query_names, dataset.mapping_names));
  MatchOptions m;
  m.pairs = pairs;
  m.features = e.out;
  m.features_ref = (ws / "features.h5").string();
  m.matcher = o.matcher;
  m.ratio = m.matcher == MatcherKind::kNearestNeighbor ? 0.8 : 0.0;
  m.out = (ws / "matches_query.h5").string();
  RunMatch(m);
  std::vector<ImagePair> retrieval;  // against the registered images only
  for (const auto& [q, db] : ExhaustivePairs(dataset.query_names, dataset.mapping_names)) {
    if (model.FindImageByName(db) != nullptr) retrieval.emplace_back(q, db);
  }
  LocalizeOptions l;
  l.reference = result.best_model_dir;
  l.queries = (ws / "query_intrinsics.txt").string();
  std::map<std::string, Camera> query_cameras;
  for (const std::string& q : dataset.query_names) query_cameras[q] = dataset.camera;
  WriteIntrinsicsList(l.queries, query_cameras);
  l.pairs = (ws / "pairs_query_registered.txt").string();
  WritePairsFile(l.pairs, retrieval);
  l.features = e.out;
  l.matches = m.out;
  l.out = (ws / "query_poses.txt").string();
  l.names = PoseNameFormat::kFull;
  l.skip_failed = true;  // a failed query counts as not localized
  std::map<std::string, Rigid3d> estimated;
  for (const auto& [q, cam_from_world] : RunLocalize(l).localized_poses) {
    estimated[q] = alignment.gt_from_model.TransformPose(cam_from_world);
  }
  return estimated;
}

void PrintResult(const DemoOptions& o, const SyntheticDataset& dataset, const Reconstruction& model,
                 const ModelAlignment& alignment, double seconds, const std::vector<PoseThreshold>& thresholds,
                 const std::vector<double>& recall) {
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "demo result (" << NameOf(o.matcher) << "):\n"
            << "  registered images  " << model.images.size() << "/" << o.num_images << "\n"
            << "  3D points          " << model.points3D.size() << "\n"
            << "  camera position    median " << alignment.median_position_error << " m, max "
            << alignment.max_position_error << " m (" << std::setprecision(2)
            << 100.0 * alignment.max_position_error / dataset.extent << "% of the " << std::setprecision(1)
            << dataset.extent << " m scene)\n"
            << std::setprecision(3) << "  camera rotation    median " << alignment.median_rotation_error_deg
            << " deg, max " << alignment.max_rotation_error_deg << " deg\n"
            << "  wall time          " << std::setprecision(1) << seconds << " s (SfM)\n";
  if (recall.empty()) return;
  std::cout << "  query localization recall (Aachen thresholds) of " << o.num_queries << " held-out views:";
  for (size_t i = 0; i < thresholds.size(); ++i) {
    std::cout << std::defaultfloat << std::setprecision(3) << "  " << thresholds[i].position_m << " m, "
              << thresholds[i].rotation_deg << " deg: " << std::fixed << std::setprecision(0) << 100.0 * recall[i]
              << "%";
  }
  std::cout << "\n";
}

void WriteDemoReport(const DemoOptions& o, const SyntheticDataset& dataset, const Reconstruction& model,
                     const ModelAlignment& alignment, double seconds, const std::vector<double>& recall,
                     const fs::path& root) {
  nlohmann::json report = {{"registered_images", model.images.size()},
                           {"images", o.num_images},
                           {"points3D", model.points3D.size()},
                           {"median_position_error_m", alignment.median_position_error},
                           {"max_position_error_m", alignment.max_position_error},
                           {"scene_extent_m", dataset.extent},
                           {"median_rotation_error_deg", alignment.median_rotation_error_deg},
                           {"max_rotation_error_deg", alignment.max_rotation_error_deg},
                           {"matcher", NameOf(o.matcher)},
                           {"seconds", seconds},
                           {"query_recall_aachen", recall},
                           {"sceneglue_version", SCENEGLUE_VERSION}};
  if (!CommandLine().empty()) report["command"] = CommandLine();
  WriteTextFileAtomically((root / "demo_report.json").string(), report.dump(2) + "\n");
}

}  // namespace

void DemoOptions::Check() const {
  SG_CHECK(!out.empty(), "demo: --out is required");
  SG_CHECK(num_images >= 3 && num_queries >= 0, "demo: --num-images must be >= 3 and --num-queries >= 0");
  SG_CHECK(max_keypoints >= 16, "demo: --max-keypoints must be >= 16, got ", max_keypoints);
}

DemoSummary RunDemo(const DemoOptions& o) {
  o.Check();
  const fs::path root = o.out;
  std::cout << "demo: rendering " << o.num_images << " views of a synthetic scene into " << (root / "scene") << "\n";
  SyntheticDatasetOptions data;
  data.num_images = o.num_images;
  data.num_queries = o.num_queries;
  data.seed = o.seed;
  const SyntheticDataset dataset = WriteSyntheticDataset(data, (root / "scene").string());
  const SfmResult result = MapScene(o, dataset, root);
  const Reconstruction model = ReadModel(result.best_model_dir);
  const ModelAlignment alignment = AlignModelToGroundTruth(model, dataset.mapping_poses);
  const std::vector<PoseThreshold> thresholds = ParsePoseThresholds("aachen");
  std::vector<double> recall;
  if (o.num_queries > 0) {
    const auto estimated = LocalizeQueries(o, dataset, result, model, alignment, root / "sfm");
    recall = EvaluateLocalization(estimated, dataset.query_poses, thresholds).all.recall;
  }
  PrintResult(o, dataset, model, alignment, result.seconds, thresholds, recall);
  WriteDemoReport(o, dataset, model, alignment, result.seconds, recall, root);
  if (o.report) {
    ReportOptions page;
    page.workspace = root.string();
    WriteReportAfterRun(page);
  }
  return {model.images.size(), model.points3D.size(), alignment.median_position_error,
          alignment.median_rotation_error_deg, recall};
}

}  // namespace sceneglue
