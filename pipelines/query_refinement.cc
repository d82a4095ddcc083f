#include "pipelines/query_refinement.h"

#include <utility>
#include <vector>

#include "refine/track_graph.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Below every reference's score (1 + its query matches to 3D points): the anchor is a reference.
constexpr float kQueryScore = 0.0f;

ImageFeatures ReferenceFeatures(const ReferenceView& view, float score, const std::string& context) {
  const ModelImage& image = *view.image;
  ImageFeatures f;
  f.width = view.gray.cols;
  f.height = view.gray.rows;
  for (const Eigen::Vector2d& p : image.points2D) {
    const Eigen::Vector2d xy = FromColmapPixel(p);
    f.keypoints.push_back(static_cast<float>(xy.x()));
    f.keypoints.push_back(static_cast<float>(xy.y()));
  }
  f.scores.assign(image.points2D.size(), score);
  if (view.features && !view.features->scales.empty()) {
    SG_CHECK(view.features->Size() == image.points2D.size(), context, ": reference image ", image.name, " has ",
             image.points2D.size(), " points2D but ", view.features->Size(), " keypoints in its features");
    f.scales = view.features->scales;
    if (!view.features->orientations.empty()) f.orientations = view.features->orientations;
  }
  return f;
}

}  // namespace

KeypointRefinementStats RefineQueryKeypoints(const cv::Mat& query_gray, ImageFeatures& query,
                                             const std::vector<RetrievedMatches>& retrieved,
                                             const std::vector<ReferenceView>& references,
                                             const KeypointRefinementOptions& options) {
  SG_CHECK(retrieved.size() == references.size(), "localize --refine: ", retrieved.size(), " retrieved images but ",
           references.size(), " reference views");
  std::vector<cv::Mat> images = {query_gray};
  std::vector<ImageFeatures> features = {query};
  std::fill(features[0].scores.begin(), features[0].scores.end(), kQueryScore);
  std::vector<size_t> counts = {query.Size()};
  // Query keypoint i matches reference r's keypoint m[i] with a 3D point: per reference, those pairs.
  std::vector<std::vector<std::pair<int, int>>> matched(references.size());
  for (size_t r = 0; r < retrieved.size(); ++r) {
    const std::vector<int32_t>& m = retrieved[r].matches.matches0;
    SG_CHECK(m.size() == query.Size(), "localize --refine: ", m.size(), " matches for ", query.Size(),
             " query keypoints (", retrieved[r].reference_name, ")");
    const ModelImage& image = *references[r].image;
    for (size_t i = 0; i < m.size(); ++i) {
      SG_CHECK(m[i] < static_cast<int32_t>(image.point3D_ids.size()), "localize --refine: query keypoint ", i,
               " matches keypoint ", m[i], " of ", retrieved[r].reference_name, ", which has ",
               image.point3D_ids.size(), " points2D");
      if (m[i] < 0 || image.point3D_ids[m[i]] == kInvalidPoint3DId) continue;
      matched[r].emplace_back(static_cast<int>(i), m[i]);
    }
  }
  for (size_t r = 0; r < references.size(); ++r) {
    images.push_back(references[r].gray);
    const float score = 1.0f + static_cast<float>(matched[r].size());  // the closest views score highest
    features.push_back(ReferenceFeatures(references[r], score, retrieved[r].reference_name));
    counts.push_back(features.back().Size());
  }
  // Each query keypoint is aligned to one of the reference observations it
  // matches, the one in the closest view: a track of two (the references are
  // fixed, and every other one would be refined only to be thrown away).
  std::vector<int> anchor_of(query.Size(), -1), anchor_keypoint(query.Size(), -1);
  for (size_t r = 0; r < matched.size(); ++r) {
    for (const auto& [i, k] : matched[r]) {
      if (anchor_of[i] < 0 || matched[r].size() > matched[anchor_of[i]].size()) {
        anchor_of[i] = static_cast<int>(r);
        anchor_keypoint[i] = k;
      }
    }
  }
  TrackGraph graph(counts);
  for (size_t i = 0; i < query.Size(); ++i) {
    if (anchor_of[i] >= 0) graph.AddMatch(0, static_cast<int>(i), anchor_of[i] + 1, anchor_keypoint[i]);
  }
  // Two query keypoints matched to one reference keypoint are split apart by
  // the graph; in every track the reference is the anchor by its score.
  const std::vector<Track> tracks = graph.Tracks(options.max_track_size, nullptr);
  KeypointRefinementOptions by_score = options;
  by_score.anchor_choice = AnchorChoice::kHighestScore;
  const KeypointRefinementStats stats = RefineKeypoints(images, features, tracks, by_score);
  query.keypoints = features[0].keypoints;  // the references are anchors: only the query's change
  return stats;
}

}  // namespace sceneglue
