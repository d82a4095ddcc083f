// `localize --refine` underneath (pipelines/query_refinement.h): a query's
// perturbed keypoints, matched to two reference images' exact observations of
// 3D points, come back to their true projections; keypoints without a 3D
// point and unmatched ones stay where they were.
#include <gtest/gtest.h>

#include "pipelines/query_refinement.h"
#include "refine_scene.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

using testing::Quantile;

TEST(QueryRefinement, QueryKeypointsMoveToTheReferenceObservationsTheyMatch) {
  const testing::RefineScene s = testing::MakeRefineScene(3);
  ASSERT_GE(s.tracks.size(), 60u);
  // Views 0 and 2 are the references (exact keypoints, every one a 3D point but
  // the last ten); view 1 the query, perturbed by up to 2 px; keypoint t
  // matches keypoint t. Two references: the query has the most matches of its
  // track, yet a reference must stay its anchor.
  std::vector<ModelImage> references(2);
  std::vector<RetrievedMatches> retrieved(2);
  std::vector<ReferenceView> views(2);
  for (int r = 0; r < 2; ++r) {
    const ImageFeatures& truth = s.truth[2 * r];
    references[r].name = "view" + std::to_string(2 * r) + ".png";
    for (size_t t = 0; t < truth.Size(); ++t) {
      references[r].points2D.push_back(ToColmapPixel({truth.keypoints[2 * t], truth.keypoints[2 * t + 1]}));
      references[r].point3D_ids.push_back(t + 10 < truth.Size() ? t : kInvalidPoint3DId);
    }
    retrieved[r].reference_name = references[r].name;
    for (size_t t = 0; t < s.truth[1].Size(); ++t) {
      retrieved[r].matches.matches0.push_back(t == 0 ? -1 : static_cast<int32_t>(t));
    }
    retrieved[r].matches.scores0.assign(s.truth[1].Size(), 1.0f);
    views[r].image = &references[r];
    views[r].gray = s.images[2 * r];
    views[r].features = &truth;  // its SIFT scales and orientations
  }

  ImageFeatures query = s.perturbed[1];
  const KeypointRefinementStats stats =
      RefineQueryKeypoints(s.images[1], query, retrieved, views, KeypointRefinementOptions{});
  std::vector<double> before, after;
  const size_t n = query.Size();
  for (size_t t = 1; t + 10 < n; ++t) {
    auto error = [&](const ImageFeatures& f) {
      return std::hypot(f.keypoints[2 * t] - s.truth[1].keypoints[2 * t], f.keypoints[2 * t + 1] - s.truth[1].keypoints[2 * t + 1]);
    };
    before.push_back(error(s.perturbed[1]));
    after.push_back(error(query));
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

}  // namespace
}  // namespace sceneglue
