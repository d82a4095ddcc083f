// `sceneglue eval relpose`: relative-pose AUC, precision and matching score of
// matches on GT pairs in SuperGlue's 38-column layout; `sceneglue eval
// relpose-pairs` writes such a file from a model with known cameras.
#include "pipelines/eval_relpose.h"
#include "pipelines/option_vocabulary.h"

#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include "scene/model_io.h"
#include "eval/relative_pose_eval.h"
#include "scene/strecha_cameras.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "colmap_bridge/database.h"
#include <filesystem>
#include <optional>
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"

namespace sceneglue {
namespace fs = std::filesystem;
namespace {

nlohmann::ordered_json PairJson(const PairPoseResult& p) {
  auto finite_or_null = [](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
    return a;
  };
  return {{"name0", p.name0},           {"name1", p.name1},
          {"keypoints0", p.num_keypoints0}, {"matches", p.num_matches},
          {"correct", p.num_correct},   {"precision", p.precision},
          {"matching_score", p.matching_score}, {"median_epipolar_px", p.median_epipolar_px},
          {"pose_error_deg", finite_or_null(p.errors_deg)},
          {"rotation_error_deg", finite_or_null(p.rotation_errors_deg)},
          {"translation_error_deg", finite_or_null(p.translation_errors_deg)}, {"inliers", p.inliers}};
}

// A pair's verified inlier matches in `db` as PairMatches (score 1; none
// where the pair has no two-view geometry).
std::optional<PairMatches> VerifiedPairMatches(const ColmapDatabase& db, const std::string& path,
                                               const std::string& name0, const std::string& name1, size_t n0,
                                               size_t n1) {
  const auto image0 = db.FindImage(name0), image1 = db.FindImage(name1);
  SG_CHECK(image0 && image1, path, ": image '", image0 ? name1 : name0, "' of pair ", name0, " ", name1,
           " is not in the database");
  PairMatches m;
  m.matches0.assign(n0, -1);
  m.scores0.assign(n0, 0.0f);
  const auto geometry = db.ReadTwoViewGeometry(image0->image_id, image1->image_id);
  if (!geometry) return m;
  for (const FeatureMatch& match : geometry->inlier_matches) {
    SG_CHECK(match.first < n0 && match.second < n1, path, ": pair ", name0, " ", name1, ": inlier match (",
             match.first, ", ", match.second, ") beyond the features' ", n0, " / ", n1, " keypoints");
    m.matches0[match.first] = static_cast<int32_t>(match.second);
    m.scores0[match.first] = 1.0f;
  }
  return m;
}

}  // namespace

void EvalRelposeOptions::Check() const {
  SG_CHECK(!pairs.empty() && !features.empty() && matches.empty() != database.empty(),
           "eval relpose: --pairs, --features and one of --matches / --database are required");
  SG_CHECK(num_seeds >= 1, "eval relpose: --seeds must be >= 1, got ", num_seeds);
}

void RunEvalRelpose(EvalRelposeOptions o) {
  o.Check();
  o.eval.seeds.clear();
  for (int s = 0; s < o.num_seeds; ++s) o.eval.seeds.push_back(static_cast<uint64_t>(s));
  o.eval.Check();
  const std::vector<RelativePosePair> gt = ReadRelativePosePairs(o.pairs);
  SG_CHECK(!gt.empty(), o.pairs, ": no pairs");
  const FeatureFileReader features(o.features);
  std::unique_ptr<H5File> matches_file;
  std::unique_ptr<ColmapDatabase> database;
  if (o.database.empty()) {
    matches_file = std::make_unique<H5File>(o.matches, H5Mode::kReadOnly);
  } else {
    SG_CHECK(fs::is_regular_file(o.database), "eval relpose: database ", o.database, " not found");
    database = std::make_unique<ColmapDatabase>(o.database);
  }
  const std::string& source = o.database.empty() ? o.matches : o.database;
  std::vector<PairPoseResult> results;
  ProgressReporter progress("relpose", gt.size(), "pairs");
  for (const RelativePosePair& pair : gt) {
    for (const std::string* name : {&pair.name0, &pair.name1}) {
      SG_CHECK(features.Has(*name), o.features, ": image '", *name, "' of pair ", pair.name0, " ", pair.name1,
               " (", o.pairs, ") has no features");
    }
    const ImageFeatures f0 = features.Read(pair.name0), f1 = features.Read(pair.name1);
    const auto m = database ? VerifiedPairMatches(*database, o.database, pair.name0, pair.name1, f0.Size(), f1.Size())
                            : ReadPairMatches(*matches_file, pair.name0, pair.name1, f0.Size(), f1.Size());
    SG_CHECK(m.has_value(), o.matches, ": pair ", pair.name0, " ", pair.name1, " has no matches");
    PairCorrespondences c;
    try {
      c = CorrespondencesFromMatches(f0, f1, *m);
    } catch (const Error& e) {
      SG_THROW(source, ": pair ", pair.name0, " ", pair.name1, ": ", e.what());
    }
    results.push_back(EvaluatePairPose(pair, f0.Size(), c, o.eval));
    progress.Advance();
  }
  progress.Finish();
  const RelativePoseReport report = SummarizeRelativePose(std::move(results), o.eval);

  std::cout << std::fixed << std::setprecision(2) << "relative pose on " << report.pairs.size() << " pairs, mean of "
            << o.num_seeds << " RANSAC seeds (" << o.eval.ransac_px << " px):";
  for (size_t t = 0; t < o.eval.auc_thresholds_deg.size(); ++t) {
    std::cout << "  AUC@" << std::setprecision(0) << o.eval.auc_thresholds_deg[t] << " " << std::setprecision(2)
              << 100 * report.auc_mean[t];
    if (o.num_seeds > 1) std::cout << " ± " << 100 * report.auc_standard_error[t];
  }
  std::cout << "\n  precision " << 100 * report.mean_precision << "%, matching score "
            << 100 * report.mean_matching_score << "%, " << std::setprecision(1) << report.mean_matches
            << " matches per pair, correct matches " << std::setprecision(3) << report.median_epipolar_px
            << " px from their GT epipolar lines (median)\n";
  for (size_t s = 0; s < report.auc_per_seed.size(); ++s) {
    std::cout << "  seed " << o.eval.seeds[s] << ":" << std::setprecision(2);
    for (double a : report.auc_per_seed[s]) std::cout << " " << 100 * a;
    std::cout << "\n";
  }
  std::cout.unsetf(std::ios::fixed);

  if (!o.out.empty()) {
    nlohmann::ordered_json j = {{"pairs_file", o.pairs},
                                {"features", o.features},
                                {"matches", o.matches},
                                {"database", o.database},
                                {"ransac_px", o.eval.ransac_px},
                                {"epipolar_threshold", o.eval.epipolar_threshold},
                                {"seeds", o.eval.seeds},
                                {"auc_thresholds_deg", o.eval.auc_thresholds_deg},
                                {"auc", report.auc_mean},
                                {"auc_standard_error", report.auc_standard_error},
                                {"auc_per_seed", report.auc_per_seed},
                                {"precision", report.mean_precision},
                                {"matching_score", report.mean_matching_score},
                                {"median_epipolar_px", report.median_epipolar_px},
                                {"matches_per_pair", report.mean_matches}};
    nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
    for (const PairPoseResult& p : report.pairs) pairs.push_back(PairJson(p));
    j["per_pair"] = pairs;
    WriteTextFileAtomically(o.out, j.dump(2) + "\n");
  }
}

void RelposePairsOptions::Check() const {
  SG_CHECK(gt_model.empty() != gt_strecha.empty(), "eval relpose-pairs: give exactly one of --gt-model or --gt-strecha");
  SG_CHECK(!out.empty(), "eval relpose-pairs: --out is required");
}

void RunRelposePairs(const RelposePairsOptions& o) {
  o.Check();
  const Reconstruction model = o.gt_model.empty() ? StrechaToModel(ReadStrechaCameras(o.gt_strecha)) : ReadModel(o.gt_model);
  std::vector<ImagePair> pairs;
  if (!o.pairs.empty()) pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
  std::vector<RelativePosePair> gt;
  try {
    gt = MakeRelativePosePairs(model, pairs);
  } catch (const Error& e) {
    SG_THROW(o.gt_model.empty() ? o.gt_strecha : o.gt_model, ": ", e.what());
  }
  WriteRelativePosePairs(o.out, gt);
  std::cout << "wrote " << gt.size() << " GT pairs to " << o.out << "\n";
}


}  // namespace sceneglue
