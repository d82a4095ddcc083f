// `sceneglue eval relpose`: relative-pose AUC, precision and matching score of
// matches on GT pairs in SuperGlue's 38-column layout; `sceneglue eval
// relpose-pairs` writes such a file from a model with known cameras.
#include "pipelines/eval_relpose.h"
#include "pipelines/option_vocabulary.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include "colmap_bridge/database.h"
#include "eval/pose_strata.h"
#include "eval/relative_pose_eval.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "scene/covisibility.h"
#include "scene/model_io.h"
#include "scene/strecha_cameras.h"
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
  return {{"name0", p.name0},
          {"name1", p.name1},
          {"keypoints0", p.num_keypoints0},
          {"matches", p.num_matches},
          {"correct", p.num_correct},
          {"precision", p.precision},
          {"matching_score", p.matching_score},
          {"median_epipolar_px", p.median_epipolar_px},
          {"pose_error_deg", finite_or_null(p.errors_deg)},
          {"rotation_error_deg", finite_or_null(p.rotation_errors_deg)},
          {"translation_error_deg", finite_or_null(p.translation_errors_deg)},
          {"inliers", p.inliers}};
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
    SG_CHECK(match.first < n0 && match.second < n1, path, ": pair ", name0, " ", name1, ": inlier match (", match.first,
             ", ", match.second, ") beyond the features' ", n0, " / ", n1, " keypoints");
    m.matches0[match.first] = static_cast<int32_t>(match.second);
    m.scores0[match.first] = 1.0f;
  }
  return m;
}

// The strata asked for: rotation quantiles of the GT pairs, overlap quantiles
// from `overlap_model` (Error naming a pair whose image it lacks).
std::vector<PoseStratum> MakeStrata(const EvalRelposeOptions& o, const std::vector<RelativePosePair>& gt) {
  std::vector<PoseStratum> strata;
  if (o.rotation_strata > 0) {
    std::vector<double> rotations;
    for (const RelativePosePair& pair : gt) rotations.push_back(RelativeRotationDeg(pair));
    strata = QuantileStrata(rotations, o.rotation_strata, StratumQuantity::kRotationDeg);
  }
  if (!o.overlap_model.empty() && o.overlap_strata > 0) {
    const Reconstruction model = ReadModel(o.overlap_model);
    std::vector<double> overlaps;
    for (const RelativePosePair& pair : gt) {
      const ModelImage* a = model.FindImageByName(pair.name0);
      const ModelImage* b = model.FindImageByName(pair.name1);
      SG_CHECK(a && b, o.overlap_model, ": image '", a ? pair.name1 : pair.name0, "' of pair ", pair.name0, " ",
               pair.name1, " (", o.pairs, ") is not in the overlap model");
      overlaps.push_back(ComputeImageOverlap(model, *a, *b).Pair());
    }
    for (PoseStratum& s : QuantileStrata(overlaps, o.overlap_strata, StratumQuantity::kOverlap)) {
      strata.push_back(std::move(s));
    }
  }
  return strata;
}

void PrintStrata(const std::vector<PoseStratumSummary>& strata, const RelativePoseEvalOptions& eval) {
  if (strata.empty()) return;
  std::cout << "  by stratum:\n";
  for (const PoseStratumSummary& s : strata) {
    const bool rotation = s.stratum.quantity == StratumQuantity::kRotationDeg;
    std::cout << "    " << std::left << std::setw(16) << s.stratum.name << std::right << std::fixed
              << std::setprecision(rotation ? 1 : 3) << (rotation ? " rotation " : " overlap ") << s.stratum.lo << "-"
              << s.stratum.hi << (rotation ? " deg" : "") << ", " << s.stratum.pairs.size() << " pairs:";
    if (s.has_auc) {
      for (size_t t = 0; t < eval.auc_thresholds_deg.size(); ++t) {
        std::cout << "  AUC@" << std::setprecision(0) << eval.auc_thresholds_deg[t] << " " << std::setprecision(2)
                  << 100 * s.auc_mean[t];
      }
    } else {
      std::cout << "  (too few pairs for an AUC)";
    }
    std::cout << std::setprecision(2) << "  precision " << 100 * s.mean_precision << "%, " << std::setprecision(1)
              << s.mean_matches << " matches per pair\n";
  }
  std::cout.unsetf(std::ios::fixed);
}

nlohmann::ordered_json StrataJson(const std::vector<PoseStratumSummary>& strata) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const PoseStratumSummary& s : strata) {
    a.push_back({{"quantity", StratumQuantityName(s.stratum.quantity)},
                 {"name", s.stratum.name},
                 {"lo", s.stratum.lo},
                 {"hi", s.stratum.hi},
                 {"pairs", s.stratum.pairs.size()},
                 {"auc", s.has_auc ? nlohmann::ordered_json(s.auc_mean) : nlohmann::ordered_json(nullptr)},
                 {"precision", s.mean_precision},
                 {"matches_per_pair", s.mean_matches}});
  }
  return a;
}

}  // namespace

void EvalRelposeOptions::Check() const {
  SG_CHECK(!pairs.empty() && !features.empty() && matches.empty() != database.empty(),
           "eval relpose: --pairs, --features and one of --matches / --database are required");
  SG_CHECK(num_seeds >= 1, "eval relpose: --seeds must be >= 1, got ", num_seeds);
  SG_CHECK(rotation_strata >= 0 && overlap_strata >= 0,
           "eval relpose: --rotation-strata and --overlap-strata must "
           "be >= 0, got ",
           rotation_strata, " and ", overlap_strata);
  SG_CHECK(min_stratum_pairs >= 1, "eval relpose: --min-stratum-pairs must be >= 1, got ", min_stratum_pairs);
  SG_CHECK(overlap_model.empty() || fs::is_directory(overlap_model), "eval relpose: --overlap-model ", overlap_model,
           " is not a model folder");
}

void RunEvalRelpose(EvalRelposeOptions o) {
  o.Check();
  o.eval.seeds.clear();
  for (int s = 0; s < o.num_seeds; ++s) o.eval.seeds.push_back(static_cast<uint64_t>(s));
  o.eval.Check();
  const std::vector<RelativePosePair> gt = ReadRelativePosePairs(o.pairs);
  SG_CHECK(!gt.empty(), o.pairs, ": no pairs");
  const std::vector<PoseStratum> strata = MakeStrata(o, gt);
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
      SG_CHECK(features.Has(*name), o.features, ": image '", *name, "' of pair ", pair.name0, " ", pair.name1, " (",
               o.pairs, ") has no features");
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
  const std::vector<PoseStratumSummary> stratum_summaries =
      SummarizeStrata(report, strata, o.eval, static_cast<size_t>(o.min_stratum_pairs));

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
  PrintStrata(stratum_summaries, o.eval);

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
                                {"matches_per_pair", report.mean_matches},
                                {"min_stratum_pairs", o.min_stratum_pairs},
                                {"strata", StrataJson(stratum_summaries)}};
    nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
    for (const PairPoseResult& p : report.pairs) pairs.push_back(PairJson(p));
    j["per_pair"] = pairs;
    WriteTextFileAtomically(o.out, j.dump(2) + "\n");
  }
}

void RelposePairsOptions::Check() const {
  SG_CHECK(gt_model.empty() != gt_strecha.empty(),
           "eval relpose-pairs: give exactly one of --gt-model or --gt-strecha");
  SG_CHECK(!out.empty(), "eval relpose-pairs: --out is required");
  SG_CHECK(min_shared_points >= 0, "eval relpose-pairs: --min-shared-points must be >= 0, got ", min_shared_points);
  SG_CHECK(min_shared_points == 0 || (pairs.empty() && !gt_model.empty()),
           "eval relpose-pairs: --min-shared-points needs --gt-model (3D points) and no --pairs");
}

void RunRelposePairs(const RelposePairsOptions& o) {
  o.Check();
  const Reconstruction model =
      o.gt_model.empty() ? StrechaToModel(ReadStrechaCameras(o.gt_strecha)) : ReadModel(o.gt_model);
  std::vector<ImagePair> pairs;
  if (!o.pairs.empty()) pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
  if (o.min_shared_points > 0) {
    for (const CovisiblePair& c : FindCovisiblePairs(model, o.min_shared_points)) {
      pairs.push_back({model.images.at(c.image_id0).name, model.images.at(c.image_id1).name});
    }
    SG_CHECK(!pairs.empty(), o.gt_model, ": no image pair shares ", o.min_shared_points, " 3D points");
  }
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
