// Labels of real training pairs from a reconstruction, on a scene with exact
// geometry: a textured wall 10 m in front of camera 0, camera 1 one metre to
// the right, a third image that triangulates most of the wall.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "eval/homography_ground_truth.h"
#include "scene/pixel_convention.h"
#include "training/keypoint_attachment.h"
#include "training/real_label_quality.h"
#include "training/real_pair_labels.h"
#include "training/real_pair_sampling.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr double kFocal = 500, kDepth = 10, kBaseline = 1;
constexpr int kWidth = 640, kHeight = 480;

// Image `cam` of the scene: camera centre at (cam_x, 0, 0), looking down +z.
Rigid3d CamFromWorld(double cam_x) { return Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-cam_x, 0, 0)); }

// The wall point seen at pixel (u, v) of camera 0 (project convention).
Eigen::Vector3d WallPoint(double u, double v) {
  const Eigen::Vector2d c = ToColmapPixel({u, v});
  return {(c.x() - kWidth / 2.0) / kFocal * kDepth, (c.y() - kHeight / 2.0) / kFocal * kDepth, kDepth};
}

Eigen::Vector2d Project(const Eigen::Vector3d& p_in_world, double cam_x) {
  const Eigen::Vector3d p = CamFromWorld(cam_x) * p_in_world;
  return FromColmapPixel({kFocal * p.x() / p.z() + kWidth / 2.0, kFocal * p.y() / p.z() + kHeight / 2.0});
}

struct Scene {
  Reconstruction model;
  ImageFeatures features[3];
  // Keypoint indices of the planted cases in image 0 / image 1.
  int tracked0 = -1, tracked1 = -1;    // one track in both images
  int out_of_view0 = -1;               // triangulated, projects left of image 1
  int no_partner0 = -1;                // not triangulated, wall depth, nothing near its projection in image 1
  int possible0 = -1, possible1 = -1;  // not triangulated, but a keypoint of image 1 sits on its projection
  int weak0 = -1;                      // the weakest keypoint: outside a budget of all but one

  void AddKeypoint(int image, const Eigen::Vector2d& xy, uint64_t point_id) {
    ModelImage& m = model.images.at(static_cast<uint32_t>(image + 1));
    m.points2D.push_back(ToColmapPixel(xy));
    m.point3D_ids.push_back(point_id);
    ImageFeatures& f = features[image];
    f.keypoints.push_back(static_cast<float>(xy.x()));
    f.keypoints.push_back(static_cast<float>(xy.y()));
    f.scores.push_back(1.0f - 1e-4f * static_cast<float>(f.scores.size()));  // strongest first
    f.descriptors.resize(f.descriptors.size() + 128, 0.0f);
    if (point_id != kInvalidPoint3DId) {
      model.points3D.at(point_id).track.push_back({m.image_id, static_cast<uint32_t>(m.points2D.size() - 1)});
    }
  }

  uint64_t AddPoint(const Eigen::Vector3d& xyz) {
    const uint64_t id = model.points3D.size() + 1;
    model.points3D[id].xyz = xyz;
    model.points3D[id].error = 0.5;
    return id;
  }
};

Scene MakeScene() {
  Scene s;
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelByName("PINHOLE").id;
  camera.width = kWidth;
  camera.height = kHeight;
  camera.params = {kFocal, kFocal, kWidth / 2.0, kHeight / 2.0};
  s.model.cameras[1] = camera;
  const double cam_x[3] = {0, kBaseline, -kBaseline};
  for (int i = 0; i < 3; ++i) {
    ModelImage image;
    image.image_id = static_cast<uint32_t>(i + 1);
    image.name = "image" + std::to_string(i) + ".jpg";
    image.camera_id = 1;
    image.cam_from_world = CamFromWorld(cam_x[i]);
    s.model.images[image.image_id] = image;
    s.features[i].descriptor_dim = 128;
    s.features[i].width = kWidth;
    s.features[i].height = kHeight;
  }
  // The tracked point, in all three images.
  const uint64_t tracked = s.AddPoint(WallPoint(400, 300));
  s.tracked0 = 0;
  s.AddKeypoint(0, Project(s.model.points3D[tracked].xyz, 0), tracked);
  s.tracked1 = 0;
  s.AddKeypoint(1, Project(s.model.points3D[tracked].xyz, kBaseline), tracked);
  s.AddKeypoint(2, Project(s.model.points3D[tracked].xyz, -kBaseline), tracked);
  // A wall grid (8 px apart in image 0) triangulated by images 0 and 2 only.
  for (double v = 60; v <= 420; v += 8) {
    for (double u = 20; u <= 620; u += 8) {
      const uint64_t id = s.AddPoint(WallPoint(u, v));
      s.AddKeypoint(0, Project(s.model.points3D[id].xyz, 0), id);
      s.AddKeypoint(2, Project(s.model.points3D[id].xyz, -kBaseline), id);
    }
  }
  // Out of view: the grid point at u = 20 lands 30 px left of image 1.
  s.out_of_view0 = 1;
  EXPECT_LT(Project(s.model.points3D[2].xyz, kBaseline).x(), -20);
  // Untriangulated keypoints between grid points (their depth is the wall's).
  s.no_partner0 = static_cast<int>(s.features[0].Size());
  s.AddKeypoint(0, {204, 204}, kInvalidPoint3DId);
  s.possible0 = static_cast<int>(s.features[0].Size());
  s.AddKeypoint(0, {300, 108}, kInvalidPoint3DId);
  s.possible1 = static_cast<int>(s.features[1].Size());
  s.AddKeypoint(1, Project(WallPoint(300, 108), kBaseline) + Eigen::Vector2d(1.0, 0.5), kInvalidPoint3DId);
  // Image 1 needs as many keypoints as the budget: far from every planted case.
  while (s.features[1].Size() < s.features[0].Size()) {
    const double k = static_cast<double>(s.features[1].Size());
    s.AddKeypoint(1, {30 + std::fmod(k * 7.0, 100.0), 400 + std::fmod(k * 3.0, 60.0)}, kInvalidPoint3DId);
  }
  s.weak0 = static_cast<int>(s.features[0].Size());
  s.AddKeypoint(0, {500, 250}, kInvalidPoint3DId);
  s.AddKeypoint(1, {500, 470}, kInvalidPoint3DId);
  s.model.Check("test scene");
  return s;
}

RealPairView View(const Scene& s, int i) {
  const ModelImage& image = s.model.images.at(static_cast<uint32_t>(i + 1));
  return {&image, &s.model.cameras.at(1), &s.features[i]};
}

int KeptPosition(const std::vector<int>& kept, int index) {
  const auto it = std::find(kept.begin(), kept.end(), index);
  return it == kept.end() ? -1 : static_cast<int>(it - kept.begin());
}

RealPairLabelOptions Options(const Scene& s) {
  RealPairLabelOptions o;
  o.num_keypoints = static_cast<int>(s.features[0].Size()) - 1;  // all but the weakest
  o.min_shared_points = 1;
  return o;
}

TEST(RealPairLabels, TracksMatchAndGeometryRulesOutPartners) {
  const Scene s = MakeScene();
  const RealPairLabelOptions o = Options(s);
  const RealPairLabels labels = LabelRealPair(s.model, View(s, 0), View(s, 1), o);
  ASSERT_EQ(labels.keypoints0.size(), static_cast<size_t>(o.num_keypoints));
  EXPECT_EQ(KeptPosition(labels.keypoints0, s.weak0), -1) << "the budget keeps the strongest keypoints";
  EXPECT_EQ(labels.keypoints0.front(), 0) << "strongest first";

  const int t0 = KeptPosition(labels.keypoints0, s.tracked0), t1 = KeptPosition(labels.keypoints1, s.tracked1);
  ASSERT_GE(t0, 0);
  ASSERT_GE(t1, 0);
  EXPECT_EQ(labels.matches0[t0], t1);
  EXPECT_EQ(labels.matches1[t1], t0);
  EXPECT_EQ(labels.source0[t0], RealLabelSource::kTrack);
  EXPECT_EQ(labels.NumMatches(), 1u);

  const int out = KeptPosition(labels.keypoints0, s.out_of_view0);
  EXPECT_EQ(labels.matches0[out], kGtUnmatched);
  EXPECT_EQ(labels.source0[out], RealLabelSource::kOutOfView);
  EXPECT_EQ(labels.in_view0[out], 0);

  const int none = KeptPosition(labels.keypoints0, s.no_partner0);
  EXPECT_EQ(labels.matches0[none], kGtUnmatched);
  EXPECT_EQ(labels.source0[none], RealLabelSource::kNoPartnerInterpolated);
  EXPECT_EQ(labels.in_view0[none], 1);

  const int maybe0 = KeptPosition(labels.keypoints0, s.possible0);
  const int maybe1 = KeptPosition(labels.keypoints1, s.possible1);
  EXPECT_EQ(labels.matches0[maybe0], kGtIgnored) << "a partner within 1.1 px is possible: no label";
  EXPECT_EQ(labels.matches1[maybe1], kGtIgnored) << "its depth range passes by keypoints of image 0";

  // Every match is mutual, every label in range.
  for (size_t k = 0; k < labels.matches0.size(); ++k) {
    const int32_t m = labels.matches0[k];
    ASSERT_GE(m, kGtIgnored);
    if (m >= 0) {
      EXPECT_EQ(labels.matches1[m], static_cast<int32_t>(k));
    }
  }
}

TEST(RealPairLabels, CovisiblePairsCountSharedPoints) {
  const Scene s = MakeScene();
  const std::vector<CovisiblePair> pairs = FindCovisiblePairs(s.model, 1);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].num_shared_points, 1);                                          // images 1-2: the track
  EXPECT_EQ(pairs[1].num_shared_points, static_cast<int>(s.model.points3D.size()));  // images 1-3: every point
  EXPECT_EQ(FindCovisiblePairs(s.model, 2).size(), 1u);
}

TEST(RealPairLabels, RefusesFeaturesThatAreNotTheModelsPoints) {
  Scene s = MakeScene();
  s.features[0].keypoints[0] += 2.0f;
  EXPECT_THROW(LabelRealPair(s.model, View(s, 0), View(s, 1), Options(s)), Error);
  RealPairLabelOptions bad = Options(s);
  bad.unmatched_distance_px = 0;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(RealLabelQuality, TrueCamerasConfirmAndWrongCamerasDoNot) {
  const Scene s = MakeScene();
  const RealPairLabels labels = LabelRealPair(s.model, View(s, 0), View(s, 1), Options(s));
  const Camera& camera = s.model.cameras.at(1);
  const RealLabelQuality right = EvaluateRealPairLabels(labels, View(s, 0), View(s, 1), {&camera, CamFromWorld(0)},
                                                        {&camera, CamFromWorld(kBaseline)}, 640, {});
  EXPECT_EQ(right.num_matches, 1u);
  EXPECT_EQ(right.num_matches_confirmed, 1u);
  EXPECT_GT(right.num_unmatched, 100u);
  // Camera 1 moved down instead of right: the track's epipolar lines miss.
  const Rigid3d wrong(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, -kBaseline, 0));
  const RealLabelQuality moved =
      EvaluateRealPairLabels(labels, View(s, 0), View(s, 1), {&camera, CamFromWorld(0)}, {&camera, wrong}, 640, {});
  EXPECT_EQ(moved.num_matches_confirmed, 0u);
}

// Unique descriptors for the track and for the possible pair make them the
// only confident nn + ratio correspondences; both lie on their GT epipolar
// lines, only the track is labelled: recall 1/2.
TEST(RealLabelQuality, RecallCountsConfidentGtConsistentCorrespondencesLabelledAsMatches) {
  Scene s = MakeScene();
  s.features[0].descriptors[128 * s.tracked0 + 0] = 1.0f;
  s.features[1].descriptors[128 * s.tracked1 + 0] = 1.0f;
  s.features[0].descriptors[128 * s.possible0 + 1] = 1.0f;
  s.features[1].descriptors[128 * s.possible1 + 1] = 1.0f;
  const RealPairLabels labels = LabelRealPair(s.model, View(s, 0), View(s, 1), Options(s));
  const Camera& camera = s.model.cameras.at(1);
  const RealLabelQuality q = EvaluateRealPairLabels(labels, View(s, 0), View(s, 1), {&camera, CamFromWorld(0)},
                                                    {&camera, CamFromWorld(kBaseline)}, 640, {});
  EXPECT_EQ(q.num_consistent, 2u);
  EXPECT_EQ(q.num_consistent_labelled, 1u);
  EXPECT_DOUBLE_EQ(q.MatchRecall(), 0.5);
  // Under cameras that move down instead of right neither is consistent.
  const Rigid3d wrong(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, -kBaseline, 0));
  EXPECT_EQ(
      EvaluateRealPairLabels(labels, View(s, 0), View(s, 1), {&camera, CamFromWorld(0)}, {&camera, wrong}, 640, {})
          .num_consistent,
      0u);
}

// Another extraction of images 0 and 2 (every keypoint 0.4 px off, plus
// keypoints where the model has none): the wall points attach to their
// moved keypoints, and pair 0-2 gets its matches from the shared 3D points
// although no label came from the features the model was built on.
TEST(KeypointAttachment, ModelPointsGoToTheNearestKeypointsOfAnotherExtraction) {
  const Scene s = MakeScene();
  ImageFeatures moved[2];
  Reconstruction model = s.model;
  size_t attached_total = 0;
  for (int v = 0; v < 2; ++v) {
    const int image = v == 0 ? 0 : 2;
    moved[v] = s.features[image];
    for (size_t k = 0; k < moved[v].Size(); ++k) moved[v].keypoints[2 * k] += 0.4f;
    const ModelImage& original = s.model.images.at(static_cast<uint32_t>(image + 1));
    const AttachedModelImage a = AttachModelPoints(original, moved[v], 1.0);
    EXPECT_EQ(a.image.points2D.size(), moved[v].Size());
    EXPECT_EQ(a.num_attached, a.num_observed) << "every observation has its keypoint 0.4 px away";
    for (size_t k = 0; k < original.point3D_ids.size(); ++k) EXPECT_EQ(a.image.point3D_ids[k], original.point3D_ids[k]);
    attached_total += a.num_attached;
    model.images.at(original.image_id) = a.image;
    // At a radius below the offset nothing attaches.
    EXPECT_EQ(AttachModelPoints(original, moved[v], 0.3).num_attached, 0u);
  }
  EXPECT_GT(attached_total, 2000u);
  RealPairLabelOptions o = Options(s);
  o.num_keypoints = static_cast<int>(moved[1].Size());
  o.reprojection_match_px = 0;  // tracks only: the matches come from the attached points
  const RealPairView v0{&model.images.at(1), &model.cameras.at(1), &moved[0]};
  const RealPairView v2{&model.images.at(3), &model.cameras.at(1), &moved[1]};
  const RealPairLabels labels = LabelRealPair(model, v0, v2, o);
  EXPECT_GT(labels.NumMatches(), 1500u);
  for (size_t k = 0; k < labels.matches0.size(); ++k) {
    if (labels.matches0[k] < 0) continue;
    EXPECT_EQ(model.images.at(1).point3D_ids[labels.keypoints0[k]],
              model.images.at(3).point3D_ids[labels.keypoints1[labels.matches0[k]]]);
  }
}

// Another extraction whose keypoints sit 4 px from every observation (half
// the grid spacing): nothing attaches, so without the model's own
// observations no keypoint has a depth; with them (depth_image) the wall's
// depth is interpolated and the keypoints match by reprojection.
TEST(KeypointAttachment, TheModelsOwnObservationsGiveDepthsToKeypointsWithoutAPoint) {
  const Scene s = MakeScene();
  ImageFeatures moved[2] = {s.features[0], s.features[2]};
  Reconstruction model = s.model;
  for (int v = 0; v < 2; ++v) {
    for (size_t k = 0; k < moved[v].Size(); ++k) moved[v].keypoints[2 * k + 1] += 4.0f;  // down: off the grid rows
    const uint32_t id = v == 0 ? 1u : 3u;
    const AttachedModelImage a = AttachModelPoints(s.model.images.at(id), moved[v], 1.0);
    EXPECT_EQ(a.num_attached, 0u);
    model.images.at(id) = a.image;
  }
  RealPairLabelOptions o = Options(s);
  o.num_keypoints = static_cast<int>(moved[1].Size());
  const RealPairView without0{&model.images.at(1), &model.cameras.at(1), &moved[0]};
  const RealPairView without2{&model.images.at(3), &model.cameras.at(1), &moved[1]};
  EXPECT_EQ(LabelRealPair(model, without0, without2, o).NumMatches(), 0u);
  const RealPairView with0{&model.images.at(1), &model.cameras.at(1), &moved[0], &s.model.images.at(1)};
  const RealPairView with2{&model.images.at(3), &model.cameras.at(1), &moved[1], &s.model.images.at(3)};
  const RealPairLabels labels = LabelRealPair(model, with0, with2, o);
  EXPECT_GT(labels.NumMatches(), 1500u);
  size_t by_reprojection = 0;
  for (size_t k = 0; k < labels.matches0.size(); ++k) {
    if (labels.matches0[k] < 0) continue;
    by_reprojection += labels.source0[k] == RealLabelSource::kReprojection;
    // The partner is the same grid point (one index in both images), moved by the same 4 px.
    EXPECT_EQ(labels.keypoints1[labels.matches0[k]], labels.keypoints0[k]);
  }
  EXPECT_EQ(by_reprojection, labels.NumMatches());
}

TEST(KeypointAttachment, TheClosestObservationWinsAKeypoint) {
  ModelImage image;
  image.name = "a.jpg";
  image.points2D = {{10.0, 10.0}, {10.6, 10.0}, {50.0, 50.0}};
  image.point3D_ids = {7, 8, kInvalidPoint3DId};
  ImageFeatures f;
  f.keypoints = {10.5f, 10.0f, 30.0f, 30.0f};  // project convention: COLMAP (11, 10.5) and (30.5, 30.5)
  f.scores = {1, 1};
  const AttachedModelImage a = AttachModelPoints(image, f, 1.0);
  EXPECT_EQ(a.num_observed, 2u);
  EXPECT_EQ(a.num_attached, 1u);
  EXPECT_EQ(a.image.point3D_ids[0], 8u) << "(10.6, 10) is 0.64 px from (11, 10.5), (10, 10) 1.1 px";
  EXPECT_EQ(a.image.point3D_ids[1], kInvalidPoint3DId);
  EXPECT_THROW(AttachModelPoints(image, f, 0.0), Error);
}

RealPairCandidate Candidate(uint32_t id, double overlap) {
  RealPairCandidate c;
  c.pair.image_id0 = id;
  c.pair.image_id1 = id + 1000;
  c.overlap = overlap;
  return c;
}

TEST(RealPairSampling, EachOverlapBinGivesAnEqualShareAndSmallBinsPassOnTheirRest) {
  std::vector<RealPairCandidate> candidates;
  uint32_t id = 0;
  for (int i = 0; i < 2; ++i) candidates.push_back(Candidate(id++, 0.15));  // bin [0.1, 0.3): 2
  for (int i = 0; i < 30; ++i) candidates.push_back(Candidate(id++, 0.4));  // [0.3, 0.5): 30
  for (int i = 0; i < 40; ++i) candidates.push_back(Candidate(id++, 0.6));  // [0.5, 0.7): 40
  for (int i = 0; i < 50; ++i) candidates.push_back(Candidate(id++, 1.0));  // [0.7, 1]: 50 (1 is inside)
  candidates.push_back(Candidate(id++, 0.05));                              // below the bins
  const OverlapSamplingOptions options;
  const std::vector<RealPairCandidate> sampled = SampleByOverlap(candidates, 20, options);
  ASSERT_EQ(sampled.size(), 20u);
  std::map<double, int> per_overlap;
  for (const RealPairCandidate& c : sampled) ++per_overlap[c.overlap];
  EXPECT_EQ(per_overlap[0.15], 2);  // all it has; its other 3 of 5 go to the rest: 6 each
  EXPECT_EQ(per_overlap[0.4], 6);
  EXPECT_EQ(per_overlap[0.6], 6);
  EXPECT_EQ(per_overlap[1.0], 6);
  EXPECT_EQ(per_overlap.count(0.05), 0u);
  for (size_t i = 1; i < sampled.size(); ++i) EXPECT_LT(sampled[i - 1].pair.image_id0, sampled[i].pair.image_id0);
  EXPECT_EQ(SampleByOverlap(candidates, 0, options).size(), candidates.size() - 1) << "0: every pair in the bins";
  EXPECT_EQ(SpreadCandidates(candidates, 10).size(), 10u);
  OverlapSamplingOptions bad;
  bad.bin_edges = {0.5, 0.3};
  EXPECT_THROW(bad.Check(), Error);
  EXPECT_EQ(ParseRealPairSampling("spread"), RealPairSampling::kSpread);
  EXPECT_THROW(ParseRealPairSampling("random"), Error);
}

}  // namespace
}  // namespace sceneglue
