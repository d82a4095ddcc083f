#include "pipelines/train_pairs.h"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>

#include "eval/homography_ground_truth.h"
#include "eval/pose_strata.h"
#include "features/feature_file.h"
#include "features/sift_extractor.h"
#include "scene/model_io.h"
#include "scene/strecha_cameras.h"
#include "training/keypoint_attachment.h"
#include "training/real_pair_cache.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/parallel_for.h"
#include "util/progress.h"
#include "util/thread_count.h"

namespace sceneglue {
namespace {

std::string Signature(const TrainPairsOptions& o) {
  const RealPairLabelOptions& l = o.labels;
  std::ostringstream s;
  s << "real:v1:" << std::filesystem::absolute(o.model).string() << ":"
    << (o.features.empty() ? std::string() : std::filesystem::absolute(o.features).string()) << ":" << l.num_keypoints
    << ":" << l.min_shared_points << ":" << l.unmatched_distance_px << ":" << l.reprojection_match_px << ":"
    << l.max_point_error_px << ":" << l.depth_neighbour_radius_px << ":" << l.min_depth_neighbours << ":"
    << l.max_depth_spread << ":" << l.triangulated_depth_uncertainty << ":" << l.interpolated_depth_uncertainty << ":"
    << l.unknown_depth_factor << ":" << o.max_pairs << ":" << o.width << "x" << o.height << ":"
    << (o.images.empty() ? "" : "topup");
  // Added 2026-12-25; the older signature stays valid for spread pairs of the model's own features.
  if (o.sampling != RealPairSampling::kSpread || !o.attach_features.empty()) {
    s << ":sampling" << static_cast<int>(o.sampling);
    for (double e : o.overlap.bin_edges) s << "," << e;
    if (!o.attach_features.empty()) {
      s << ":attach:" << std::filesystem::absolute(o.attach_features).string() << ":" << o.attach_radius_px;
    }
  }
  return s.str();
}

// Label counts and quality of the written pairs `members` (indices into `labels`).
struct StratumCounts {
  size_t pairs = 0, matches = 0, unmatched = 0, ignored = 0;
  RealLabelQuality quality;
};

StratumCounts CountStratum(const std::vector<size_t>& members, const std::vector<const RealPairLabels*>& labels,
                           const std::vector<RealLabelQuality>& quality) {
  StratumCounts c;
  for (size_t i : members) {
    ++c.pairs;
    for (const auto* side : {&labels[i]->matches0, &labels[i]->matches1}) {
      for (int32_t m : *side) {
        if (m >= 0)
          ++c.matches;
        else if (m == kGtUnmatched)
          ++c.unmatched;
        else
          ++c.ignored;
      }
    }
    c.quality += quality[i];
  }
  c.matches /= 2;  // counted from both images
  return c;
}

// The written pairs by overlap bin and by terciles of their rotation.
nlohmann::ordered_json StrataJson(const std::vector<RealPairCandidate>& written,
                                  const std::vector<const RealPairLabels*>& labels,
                                  const std::vector<RealLabelQuality>& quality, const TrainPairsOptions& o,
                                  bool has_quality) {
  std::vector<PoseStratum> strata;
  std::vector<double> rotations, overlaps;
  for (const RealPairCandidate& c : written) {
    rotations.push_back(c.rotation_deg);
    overlaps.push_back(c.overlap);
  }
  strata = QuantileStrata(rotations, 3, StratumQuantity::kRotationDeg);
  const std::vector<double>& edges = o.overlap.bin_edges;
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    PoseStratum s;
    s.quantity = StratumQuantity::kOverlap;
    s.lo = edges[b], s.hi = edges[b + 1];
    std::ostringstream name;
    name << "overlap " << edges[b] << "-" << edges[b + 1];
    s.name = name.str();
    for (size_t i = 0; i < overlaps.size(); ++i) {
      if (OverlapBin(overlaps[i], o.overlap) == static_cast<int>(b)) s.pairs.push_back(i);
    }
    strata.push_back(std::move(s));
  }
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const PoseStratum& s : strata) {
    const StratumCounts c = CountStratum(s.pairs, labels, quality);
    nlohmann::ordered_json j = {{"quantity", StratumQuantityName(s.quantity)},
                                {"name", s.name},
                                {"lo", s.lo},
                                {"hi", s.hi},
                                {"pairs", c.pairs},
                                {"matches", c.matches},
                                {"unmatched", c.unmatched},
                                {"ignored", c.ignored}};
    if (has_quality) {
      j["match_precision"] = c.quality.MatchPrecision();
      j["match_recall"] = c.quality.MatchRecall();
      j["unmatched_contradicted_share"] = c.quality.UnmatchedContradictedShare();
    }
    a.push_back(j);
  }
  return a;
}

nlohmann::ordered_json SummaryJson(const TrainPairsSummary& s, const TrainPairsOptions& o) {
  nlohmann::ordered_json j = {{"model", o.model},
                              {"features", o.features},
                              {"attach_features", o.attach_features},
                              {"keypoints", o.labels.num_keypoints},
                              {"sampling", RealPairSamplingNames()[static_cast<size_t>(o.sampling)]},
                              {"overlap_bins", o.overlap.bin_edges},
                              {"observations", s.num_observations},
                              {"attached_observations", s.num_attached},
                              {"covisible_pairs", s.num_covisible_pairs},
                              {"pairs", s.num_pairs},
                              {"skipped_pairs", s.num_skipped},
                              {"topped_up_images", s.num_topped_up_images},
                              {"matches", s.num_matches},
                              {"unmatched", s.num_unmatched},
                              {"unmatched_out_of_view", s.num_unmatched_out_of_view},
                              {"ignored", s.num_ignored},
                              {"seconds", s.seconds}};
  if (s.has_quality) {
    j["quality"] = {{"gt", o.gt_strecha.empty() ? o.gt_model : o.gt_strecha},
                    {"epipolar_threshold_canonical_px", o.quality.epipolar_threshold_px},
                    {"matches", s.quality.num_matches},
                    {"matches_confirmed", s.quality.num_matches_confirmed},
                    {"match_precision", s.quality.MatchPrecision()},
                    {"consistent_confident_matches", s.quality.num_consistent},
                    {"match_recall", s.quality.MatchRecall()},
                    {"unmatched", s.quality.num_unmatched},
                    {"unmatched_contradicted", s.quality.num_unmatched_contradicted},
                    {"unmatched_contradicted_share", s.quality.UnmatchedContradictedShare()}};
  }
  return j;
}

}  // namespace

void TrainPairsOptions::Check() const {
  SG_CHECK(!model.empty() && !out.empty() && (!features.empty() || !attach_features.empty()),
           "train-pairs: --model, --out and --features (or --attach-features) are required");
  SG_CHECK(gt_strecha.empty() || gt_model.empty(), "train-pairs: give --gt-strecha or --gt-model, not both");
  SG_CHECK(width > 0 && height > 0, "train-pairs: the training frame must be positive");
  SG_CHECK(attach_radius_px > 0, "train-pairs: --attach-radius must be > 0, got ", attach_radius_px);
  labels.Check();
  quality.Check();
  overlap.Check();
  CheckOutputIsNotAnInput("--out", out, {{"--features", features}, {"--attach-features", attach_features}});
}

namespace {

// Each registered image's features to label (topped up where asked); with
// attach_features the model's images are replaced by ones whose points2D are
// those features (`model` is modified).
std::map<uint32_t, ImageFeatures> LoadLabelFeatures(const TrainPairsOptions& o, Reconstruction& model,
                                                    TrainPairsSummary& summary) {
  const std::string& path = o.attach_features.empty() ? o.features : o.attach_features;
  const FeatureFileReader features(path);
  std::map<uint32_t, ImageFeatures> out;
  for (auto& [id, image] : model.images) {
    SG_CHECK(features.Has(image.name), path, ": image '", image.name, "' of the model ", o.model, " has no features");
    ImageFeatures f = features.Read(image.name);
    if (!o.images.empty() && static_cast<int>(f.Size()) < o.labels.num_keypoints) {
      // Seeded by the name, so a rerun writes the same pairs.
      const uint64_t seed = std::hash<std::string>{}(image.name);
      f = SiftExtractor(SiftOptions{})
              .TopUpWithRandomKeypoints(ReadGrayImage(o.images + "/" + image.name), f, o.labels.num_keypoints, seed);
      ++summary.num_topped_up_images;
    }
    if (!o.attach_features.empty()) {
      const Camera& camera = model.cameras.at(image.camera_id);
      const double px_per_frame =
          static_cast<double>(std::max(camera.width, camera.height)) / std::max(o.width, o.height);
      AttachedModelImage attached = AttachModelPoints(image, f, o.attach_radius_px * px_per_frame);
      summary.num_observations += attached.num_observed;
      summary.num_attached += attached.num_attached;
      image = std::move(attached.image);
    }
    out.emplace(id, std::move(f));
  }
  return out;
}

std::vector<RealPairCandidate> ChoosePairs(const TrainPairsOptions& o, const Reconstruction& model,
                                           TrainPairsSummary& summary) {
  const std::vector<CovisiblePair> covisible = FindCovisiblePairs(model, o.labels.min_shared_points);
  summary.num_covisible_pairs = covisible.size();
  const std::vector<RealPairCandidate> scored = ScoreCovisiblePairs(model, covisible);
  std::vector<RealPairCandidate> pairs = o.sampling == RealPairSampling::kSpread
                                             ? SpreadCandidates(scored, o.max_pairs)
                                             : SampleByOverlap(scored, o.max_pairs, o.overlap);
  SG_CHECK(!pairs.empty(), o.model, ": no image pair shares ", o.labels.min_shared_points, " 3D points",
           o.sampling == RealPairSampling::kSpread ? "" : " inside the overlap bins");
  return pairs;
}

}  // namespace

TrainPairsSummary RunTrainPairs(const TrainPairsOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  Reconstruction model = ReadModel(o.model);
  TrainPairsSummary summary;
  // Pairs are chosen on the model's own tracks, before any attachment.
  const std::vector<RealPairCandidate> pairs = ChoosePairs(o, model, summary);
  const Reconstruction registered = model;  // the model's own images: depths of all their observations
  const std::map<uint32_t, ImageFeatures> image_features = LoadLabelFeatures(o, model, summary);
  std::optional<Reconstruction> gt;
  if (!o.gt_strecha.empty()) gt = StrechaToModel(ReadStrechaCameras(o.gt_strecha));
  if (!o.gt_model.empty()) gt = ReadModel(o.gt_model);

  auto view_of = [&](uint32_t id) {
    const ModelImage& image = model.images.at(id);
    const ModelImage* own = o.attach_features.empty() ? nullptr : &registered.images.at(id);
    return RealPairView{&image, &model.cameras.at(image.camera_id), &image_features.at(id), own};
  };
  std::vector<std::optional<RealPairLabels>> labels(pairs.size());
  std::vector<RealLabelQuality> quality(pairs.size());
  std::mutex mutex;
  ProgressReporter progress("train-pairs", pairs.size(), "pairs");
  ParallelFor(pairs.size(), ResolveThreadCount(o.threads).threads, [&](size_t i) {
    const RealPairView v0 = view_of(pairs[i].pair.image_id0), v1 = view_of(pairs[i].pair.image_id1);
    if (static_cast<int>(v0.features->Size()) >= o.labels.num_keypoints &&
        static_cast<int>(v1.features->Size()) >= o.labels.num_keypoints) {
      labels[i] = LabelRealPair(model, v0, v1, o.labels);
      if (gt) {
        const ModelImage* g0 = gt->FindImageByName(v0.image->name);
        const ModelImage* g1 = gt->FindImageByName(v1.image->name);
        SG_CHECK(g0 && g1, "train-pairs: the GT cameras lack image ", g0 ? v1.image->name : v0.image->name);
        quality[i] = EvaluateRealPairLabels(*labels[i], v0, v1, {&gt->cameras.at(g0->camera_id), g0->cam_from_world},
                                            {&gt->cameras.at(g1->camera_id), g1->cam_from_world},
                                            std::max(o.width, o.height), o.quality);
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    progress.Advance();
  });
  progress.Finish();

  std::vector<RealPairCacheEntry> entries;
  std::vector<RealPairCandidate> written;
  std::vector<const RealPairLabels*> written_labels;
  std::vector<RealLabelQuality> written_quality;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!labels[i]) {
      ++summary.num_skipped;
      continue;
    }
    const RealPairLabels& l = *labels[i];
    entries.push_back({&l, &image_features.at(pairs[i].pair.image_id0), &image_features.at(pairs[i].pair.image_id1)});
    written.push_back(pairs[i]);
    written_labels.push_back(&l);
    written_quality.push_back(quality[i]);
    for (const auto* source : {&l.source0, &l.source1}) {
      summary.num_unmatched_out_of_view += std::count(source->begin(), source->end(), RealLabelSource::kOutOfView);
    }
  }
  std::vector<size_t> all(written.size());
  std::iota(all.begin(), all.end(), 0);
  const StratumCounts totals = CountStratum(all, written_labels, written_quality);
  summary.num_matches = totals.matches;
  summary.num_unmatched = totals.unmatched;
  summary.num_ignored = totals.ignored;
  summary.quality = totals.quality;
  summary.num_pairs = entries.size();
  summary.has_quality = gt.has_value();
  SG_CHECK(!entries.empty(), o.model, ": every chosen pair has an image with fewer than ", o.labels.num_keypoints,
           " keypoints");
  WriteRealPairCache(o.out, entries, o.width, o.height, Signature(o));
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::ordered_json report = SummaryJson(summary, o);
  report["strata"] = StrataJson(written, written_labels, written_quality, o, summary.has_quality);
  WriteTextFileAtomically(o.report.empty() ? o.out + ".json" : o.report, report.dump(2) + "\n");
  return summary;
}

}  // namespace sceneglue
