#include "pipelines/query_refinement.h"

#include "refine/track_graph.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr float kQueryScore = 0.0f;      // below every reference observation:
constexpr float kReferenceScore = 1.0f;  // the anchor of a track is a reference one

ImageFeatures ReferenceFeatures(const ReferenceView& view, const std::string& context) {
  const ModelImage& image = *view.image;
  ImageFeatures f;
  f.width = view.gray.cols;
  f.height = view.gray.rows;
  for (const Eigen::Vector2d& p : image.points2D) {
    const Eigen::Vector2d xy = FromColmapPixel(p);
    f.keypoints.push_back(static_cast<float>(xy.x()));
    f.keypoints.push_back(static_cast<float>(xy.y()));
  }
  f.scores.assign(image.points2D.size(), kReferenceScore);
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
  for (size_t r = 0; r < references.size(); ++r) {
    images.push_back(references[r].gray);
    features.push_back(ReferenceFeatures(references[r], retrieved[r].reference_name));
    counts.push_back(features.back().Size());
  }
  TrackGraph graph(counts);
  for (size_t r = 0; r < retrieved.size(); ++r) {
    const std::vector<int32_t>& m = retrieved[r].matches.matches0;
    SG_CHECK(m.size() == query.Size(), "localize --refine: ", m.size(), " matches for ", query.Size(),
             " query keypoints (", retrieved[r].reference_name, ")");
    const ModelImage& image = *references[r].image;
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i] < 0 || image.point3D_ids.at(m[i]) == kInvalidPoint3DId) continue;
      graph.AddMatch(0, static_cast<int>(i), static_cast<int>(r + 1), m[i]);
    }
  }
  const std::vector<Track> tracks = graph.Tracks(options.max_track_size, nullptr);
  // The query matches every reference of its track (the most matches): the anchor is a reference by its score.
  KeypointRefinementOptions by_score = options;
  by_score.anchor_choice = AnchorChoice::kHighestScore;
  const KeypointRefinementStats stats = RefineKeypoints(images, features, tracks, by_score);
  query.keypoints = features[0].keypoints;  // the references are anchors or ignored: only the query's go back
  return stats;
}

}  // namespace sceneglue
