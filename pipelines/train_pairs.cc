#include "pipelines/train_pairs.h"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "eval/homography_ground_truth.h"
#include "features/feature_file.h"
#include "features/sift_extractor.h"
#include "scene/model_io.h"
#include "scene/strecha_cameras.h"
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
    << std::filesystem::absolute(o.features).string() << ":" << l.num_keypoints << ":" << l.min_shared_points << ":"
    << l.unmatched_distance_px << ":" << l.reprojection_match_px << ":" << l.max_point_error_px << ":" << l.depth_neighbour_radius_px << ":"
    << l.min_depth_neighbours << ":" << l.max_depth_spread << ":" << l.triangulated_depth_uncertainty << ":"
    << l.interpolated_depth_uncertainty << ":" << l.unknown_depth_factor << ":" << o.max_pairs << ":" << o.width
    << "x" << o.height << ":" << (o.images.empty() ? "" : "topup");
  return s.str();
}

// Evenly spread `count` of `pairs` (all when count is 0 or larger).
std::vector<CovisiblePair> SpreadPairs(const std::vector<CovisiblePair>& pairs, size_t count) {
  if (count == 0 || count >= pairs.size()) return pairs;
  std::vector<CovisiblePair> out;
  for (size_t i = 0; i < count; ++i) out.push_back(pairs[i * pairs.size() / count]);
  return out;
}

nlohmann::ordered_json SummaryJson(const TrainPairsSummary& s, const TrainPairsOptions& o) {
  nlohmann::ordered_json j = {{"model", o.model},
                              {"features", o.features},
                              {"keypoints", o.labels.num_keypoints},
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
                    {"unmatched", s.quality.num_unmatched},
                    {"unmatched_contradicted", s.quality.num_unmatched_contradicted},
                    {"unmatched_contradicted_share", s.quality.UnmatchedContradictedShare()}};
  }
  return j;
}

}  // namespace

void TrainPairsOptions::Check() const {
  SG_CHECK(!model.empty() && !features.empty() && !out.empty(),
           "train-pairs: --model, --features and --out are required");
  SG_CHECK(gt_strecha.empty() || gt_model.empty(), "train-pairs: give --gt-strecha or --gt-model, not both");
  SG_CHECK(width > 0 && height > 0, "train-pairs: the training frame must be positive");
  labels.Check();
  quality.Check();
  CheckOutputIsNotAnInput("--out", out, {{"--features", features}});
}

TrainPairsSummary RunTrainPairs(const TrainPairsOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  const Reconstruction model = ReadModel(o.model);
  const FeatureFileReader features(o.features);
  TrainPairsSummary summary;
  std::map<uint32_t, ImageFeatures> image_features;
  for (const auto& [id, image] : model.images) {
    SG_CHECK(features.Has(image.name), o.features, ": image '", image.name, "' of the model ", o.model,
             " has no features");
    ImageFeatures f = features.Read(image.name);
    if (!o.images.empty() && static_cast<int>(f.Size()) < o.labels.num_keypoints) {
      // Seeded by the name, so a rerun writes the same pairs.
      const uint64_t seed = std::hash<std::string>{}(image.name);
      f = SiftExtractor(SiftOptions{}).TopUpWithRandomKeypoints(ReadGrayImage(o.images + "/" + image.name), f,
                                                                o.labels.num_keypoints, seed);
      ++summary.num_topped_up_images;
    }
    image_features.emplace(id, std::move(f));
  }
  std::optional<Reconstruction> gt;
  if (!o.gt_strecha.empty()) gt = StrechaToModel(ReadStrechaCameras(o.gt_strecha));
  if (!o.gt_model.empty()) gt = ReadModel(o.gt_model);

  const std::vector<CovisiblePair> covisible = FindCovisiblePairs(model, o.labels.min_shared_points);
  summary.num_covisible_pairs = covisible.size();
  const std::vector<CovisiblePair> pairs = SpreadPairs(covisible, o.max_pairs);
  SG_CHECK(!pairs.empty(), o.model, ": no image pair shares ", o.labels.min_shared_points, " 3D points");

  auto view_of = [&](uint32_t id) {
    const ModelImage& image = model.images.at(id);
    return RealPairView{&image, &model.cameras.at(image.camera_id), &image_features.at(id)};
  };
  std::vector<std::optional<RealPairLabels>> labels(pairs.size());
  std::vector<RealLabelQuality> quality(pairs.size());
  std::mutex mutex;
  ProgressReporter progress("train-pairs", pairs.size(), "pairs");
  ParallelFor(pairs.size(), ResolveThreadCount(o.threads).threads, [&](size_t i) {
    const RealPairView v0 = view_of(pairs[i].image_id0), v1 = view_of(pairs[i].image_id1);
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
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!labels[i]) {
      ++summary.num_skipped;
      continue;
    }
    const RealPairLabels& l = *labels[i];
    entries.push_back({&l, &image_features.at(pairs[i].image_id0), &image_features.at(pairs[i].image_id1)});
    for (const auto* side : {&l.matches0, &l.matches1}) {
      for (int32_t m : *side) {
        if (m >= 0) ++summary.num_matches;
        else if (m == kGtUnmatched) ++summary.num_unmatched;
        else ++summary.num_ignored;
      }
    }
    for (const auto* source : {&l.source0, &l.source1}) {
      summary.num_unmatched_out_of_view += std::count(source->begin(), source->end(), RealLabelSource::kOutOfView);
    }
    if (gt) summary.quality += quality[i];
  }
  summary.num_matches /= 2;  // counted from both images
  summary.num_pairs = entries.size();
  summary.has_quality = gt.has_value();
  SG_CHECK(!entries.empty(), o.model, ": every covisible pair has an image with fewer than ", o.labels.num_keypoints,
           " keypoints");
  WriteRealPairCache(o.out, entries, o.width, o.height, Signature(o));
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteTextFileAtomically(o.report.empty() ? o.out + ".json" : o.report, SummaryJson(summary, o).dump(2) + "\n");
  return summary;
}

}  // namespace sceneglue
