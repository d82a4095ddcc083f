// `localize --refine` underneath (pipelines/query_refinement.h): a query's
// perturbed keypoints, matched to two reference images' exact observations of
// 3D points, come back to their true projections; keypoints without a 3D
// point and unmatched ones stay where they were.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "pipelines/query_refinement.h"
#include "refine_scene.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

using testing::Quantile;

// Views 0 and 2 are the references (every keypoint a 3D point but the last
// ten); view 1 the query, perturbed by up to 2 px; query keypoint t matches
// reference keypoint t where `matches(r, t)`.
struct QueryScene {
  testing::RefineScene s;
  std::vector<ImageFeatures> reference_features;
  std::vector<ModelImage> references = std::vector<ModelImage>(2);
  std::vector<RetrievedMatches> retrieved = std::vector<RetrievedMatches>(2);
  std::vector<ReferenceView> views = std::vector<ReferenceView>(2);

  QueryScene(const std::vector<ImageFeatures>& reference_keypoints, const std::function<bool(int, size_t)>& matches)
      : s(testing::MakeRefineScene(3)), reference_features(reference_keypoints) {
    for (int r = 0; r < 2; ++r) {
      const ImageFeatures& f = reference_features[r];
      references[r].name = "view" + std::to_string(2 * r) + ".png";
      for (size_t t = 0; t < f.Size(); ++t) {
        references[r].points2D.push_back(ToColmapPixel({f.keypoints[2 * t], f.keypoints[2 * t + 1]}));
        references[r].point3D_ids.push_back(t + 10 < f.Size() ? t : kInvalidPoint3DId);
      }
      retrieved[r].reference_name = references[r].name;
      for (size_t t = 0; t < s.truth[1].Size(); ++t) {
        retrieved[r].matches.matches0.push_back(matches(r, t) ? static_cast<int32_t>(t) : -1);
      }
      retrieved[r].matches.scores0.assign(s.truth[1].Size(), 1.0f);
      views[r].image = &references[r];
      views[r].gray = s.images[2 * r];
      views[r].features = &reference_features[r];  // its SIFT scales and orientations
    }
  }
  // Distance of query keypoint t to its true projection.
  double Error(const ImageFeatures& query, size_t t) const {
    return std::hypot(query.keypoints[2 * t] - s.truth[1].keypoints[2 * t],
                      query.keypoints[2 * t + 1] - s.truth[1].keypoints[2 * t + 1]);
  }
};

TEST(QueryRefinement, QueryKeypointsMoveToTheReferenceObservationsTheyMatch) {
  const testing::RefineScene truth = testing::MakeRefineScene(3);
  // Two exact references: the query has the most matches of its track, yet a reference must stay its anchor.
  QueryScene q({truth.truth[0], truth.truth[2]}, [](int, size_t t) { return t != 0; });
  const testing::RefineScene& s = q.s;
  ASSERT_GE(s.tracks.size(), 60u);
  const std::vector<RetrievedMatches>& retrieved = q.retrieved;
  const std::vector<ReferenceView>& views = q.views;
  ImageFeatures query = s.perturbed[1];
  const KeypointRefinementStats stats =
      RefineQueryKeypoints(s.images[1], query, retrieved, views, KeypointRefinementOptions{});
  std::vector<double> before, after;
  const size_t n = query.Size();
  for (size_t t = 1; t + 10 < n; ++t) {
    before.push_back(q.Error(s.perturbed[1], t));
    after.push_back(q.Error(query, t));
  }
  EXPECT_GT(Quantile(before, 0.5), 1.0);
  EXPECT_LE(Quantile(after, 0.5), 0.2) << "moved " << stats.num_moved << " of " << stats.num_observations;
  EXPECT_EQ(stats.num_tracks, n - 11) << "one track per query keypoint matched to a 3D point";
  for (size_t t : {size_t{0}, n - 1, n - 5}) {  // unmatched, or matched to a keypoint without a 3D point
    EXPECT_EQ(query.keypoints[2 * t], s.perturbed[1].keypoints[2 * t]) << "keypoint " << t;
    EXPECT_EQ(query.keypoints[2 * t + 1], s.perturbed[1].keypoints[2 * t + 1]);
  }
  EXPECT_EQ(query.scores, s.perturbed[1].scores) << "only the keypoints change";
  EXPECT_THROW(RefineQueryKeypoints(s.images[1], query, retrieved, {}, KeypointRefinementOptions{}), Error);
}

TEST(QueryRefinement, TheAnchorIsTheReferenceWithTheMostQueryMatches) {
  // The first reference's keypoints are all 1 px off and it matches every
  // other query keypoint; the second is exact and matches them all. A query
  // keypoint matched to both aligns to the second (the closer view by its
  // matches), not to the first one listed.
  const testing::RefineScene truth = testing::MakeRefineScene(3);
  ImageFeatures shifted = truth.truth[0];
  for (size_t t = 0; t < shifted.Size(); ++t) shifted.keypoints[2 * t] += 1.0f;
  QueryScene q({shifted, truth.truth[2]}, [](int r, size_t t) { return r == 1 || t % 2 == 0; });
  ImageFeatures query = q.s.truth[1];  // exact: any move is towards the wrong anchor
  RefineQueryKeypoints(q.s.images[1], query, q.retrieved, q.views, KeypointRefinementOptions{});
  std::vector<double> both;
  for (size_t t = 0; t + 10 < query.Size(); t += 2) both.push_back(q.Error(query, t));
  ASSERT_GE(both.size(), 30u);
  EXPECT_LE(Quantile(both, 0.5), 0.2) << "aligned to the 1-px-off reference";

  // Swapped counts: the shifted reference matches them all and becomes the anchor, so the query follows it.
  QueryScene swapped({shifted, truth.truth[2]}, [](int r, size_t t) { return r == 0 || t % 2 == 0; });
  ImageFeatures followed = swapped.s.truth[1];
  RefineQueryKeypoints(swapped.s.images[1], followed, swapped.retrieved, swapped.views, KeypointRefinementOptions{});
  std::vector<double> moved;
  for (size_t t = 0; t + 10 < followed.Size(); t += 2) moved.push_back(swapped.Error(followed, t));
  EXPECT_GE(Quantile(moved, 0.5), 0.5) << "the query keypoints should follow the anchor they were aligned to";
}

}  // namespace
}  // namespace sceneglue
