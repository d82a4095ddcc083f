// Non-planar training pairs: the labels follow the scene geometry (every GT
// match lies on its epipolar line and its descriptors agree), occlusions
// exist and are labelled unmatched, and a pair is reproducible from its seed.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "synthetic/textured_scene.h"
#include "training/rendered_training_pairs.h"
#include "training/training_pairs.h"
#include "util/error.h"

namespace sceneglue {
namespace {

std::vector<cv::Mat> Photos() {
  std::vector<cv::Mat> photos;
  for (int i = 0; i < 3; ++i) photos.push_back(RenderTexturedScene(TexturedSceneOptions{}, 40 + i));
  return photos;
}

TrainingPairOptions Options() {
  TrainingPairOptions o = TrainingPairPreset("broad");
  o.num_keypoints = 384;
  o.rendered_share = 1.0;
  return o;
}

// Distance of x1 from the epipolar line of x0 (pixel centres at integers, as features are).
double EpipolarDistance(const RenderedTrainingPair& p, const float* x0, const float* x1) {
  const Rigid3d b_from_a = p.cam1_from_world * p.cam0_from_world.Inverse();
  const Eigen::Matrix3d essential = CrossProductMatrix(b_from_a.translation) * b_from_a.rotation.toRotationMatrix();
  auto k_inverse = [](const PinholeIntrinsics& in) {
    Eigen::Matrix3d k;
    k << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1;
    return Eigen::Matrix3d(k.inverse());
  };
  const Eigen::Matrix3d fundamental = k_inverse(p.intrinsics1).transpose() * essential * k_inverse(p.intrinsics0);
  const Eigen::Vector3d a(x0[0] + 0.5, x0[1] + 0.5, 1), b(x1[0] + 0.5, x1[1] + 0.5, 1);
  const Eigen::Vector3d line = fundamental * a;
  return std::abs(b.dot(line)) / std::hypot(line.x(), line.y());
}

TEST(RenderedTrainingPairs, MatchesFollowTheSceneGeometryAndOcclusionsExist) {
  const std::vector<cv::Mat> photos = Photos();
  TrainingPairOptions options = Options();
  options.rendered.max_occluders = 3;
  int total_matches = 0, total_occluded = 0;
  double matched_distance = 0, random_distance = 0;
  int matched_count = 0, random_count = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const RenderedTrainingPair r = GenerateRenderedTrainingPair(photos, options, seed);
    const TrainingPair& pair = r.pair;
    ASSERT_EQ(pair.features0.Size(), 384u);
    ASSERT_EQ(pair.features1.Size(), 384u);
    EXPECT_EQ(r.stats.num_visible + r.stats.num_occluded + r.stats.num_out_of_view, 384);
    total_occluded += r.stats.num_occluded;
    // Labelled matched only where the exact projection is the visible surface.
    EXPECT_LE(static_cast<int>(pair.ground_truth.NumMatches()), r.stats.num_visible);
    // The overlap visibility label is exactly the occlusion test's "visible", and every GT match is in view.
    ASSERT_EQ(pair.ground_truth.in_view0.size(), 384u);
    EXPECT_EQ(std::count(pair.ground_truth.in_view0.begin(), pair.ground_truth.in_view0.end(), 1), r.stats.num_visible);
    for (size_t i = 0; i < pair.features0.Size(); ++i) {
      if (pair.ground_truth.matches0[i] >= 0) {
        EXPECT_EQ(pair.ground_truth.in_view0[i], 1) << i;
      }
    }
    const size_t dim = pair.features0.descriptors.size() / pair.features0.Size();
    for (size_t i = 0; i < pair.features0.Size(); ++i) {
      const int32_t j = pair.ground_truth.matches0[i];
      if (j >= 0) {
        ++total_matches;
        EXPECT_EQ(pair.ground_truth.matches1[j], static_cast<int32_t>(i));
        // GT matches are within 3 px of the exact reprojection: on the epipolar line.
        EXPECT_LT(EpipolarDistance(r, &pair.features0.keypoints[2 * i], &pair.features1.keypoints[2 * j]), 3.01)
            << "seed " << seed << " keypoint " << i;
      }
      auto distance = [&](size_t a, size_t b) {
        double sum = 0;
        for (size_t c = 0; c < dim; ++c) {
          const double d = pair.features0.descriptors[a * dim + c] - pair.features1.descriptors[b * dim + c];
          sum += d * d;
        }
        return std::sqrt(sum);
      };
      if (j >= 0) {
        matched_distance += distance(i, j);
        ++matched_count;
      }
      random_distance += distance(i, (i * 7 + 3) % pair.features1.Size());
      ++random_count;
    }
  }
  // A wide-baseline pair still shares a good part of the scene, and some
  // keypoints project into the other view behind an occluder.
  EXPECT_GT(total_matches, 4 * 384 / 10);
  EXPECT_GT(total_occluded, 0);
  // Labels point at the same surface: matched descriptors are much closer than random ones.
  ASSERT_GT(matched_count, 0);
  EXPECT_LT(matched_distance / matched_count, 0.75 * random_distance / random_count);
}

TEST(RenderedTrainingPairs, WithoutOccludersFewerPointsAreOccluded) {
  const std::vector<cv::Mat> photos = Photos();
  TrainingPairOptions with = Options(), without = Options();
  with.rendered.min_boxes = without.rendered.min_boxes = 0;
  with.rendered.max_boxes = without.rendered.max_boxes = 0;
  without.rendered.max_occluders = 0;
  int occluded_without = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    occluded_without += GenerateRenderedTrainingPair(photos, without, seed).stats.num_occluded;
  }
  // Ground and two walls seen from the front occlude nothing (the walls' far
  // ends may hide behind each other only at grazing angles).
  EXPECT_LE(occluded_without, 3 * 384 / 20);
}

TEST(RenderedTrainingPairs, AreReproducibleFromTheirSeed) {
  const std::vector<cv::Mat> photos = Photos();
  const TrainingPairOptions options = Options();
  const RenderedTrainingPair a = GenerateRenderedTrainingPair(photos, options, 9);
  const RenderedTrainingPair b = GenerateRenderedTrainingPair(photos, options, 9);
  const RenderedTrainingPair c = GenerateRenderedTrainingPair(photos, options, 10);
  EXPECT_EQ(a.pair.features0.keypoints, b.pair.features0.keypoints);
  EXPECT_EQ(a.pair.features1.descriptors, b.pair.features1.descriptors);
  EXPECT_EQ(a.pair.ground_truth.matches0, b.pair.ground_truth.matches0);
  EXPECT_NE(a.pair.features0.keypoints, c.pair.features0.keypoints);
}

TEST(RenderedTrainingPairs, OptionsRejectBadValues) {
  const std::vector<cv::Mat> photos = Photos();
  TrainingPairOptions o = Options();
  o.rendered.min_distance_m = 1.0;  // inside the boxes' region
  EXPECT_THROW(GenerateRenderedTrainingPair(photos, o, 1), Error);
  o = Options();
  o.rendered.max_baseline_deg = 95;
  EXPECT_THROW(o.Check(), Error);
  o = Options();
  o.rendered_share = 1.5;
  EXPECT_THROW(o.Check(), Error);
  EXPECT_THROW(GenerateRenderedTrainingPair({}, Options(), 1), Error);
}

// split.txt (written by the trainer, read by `eval homography --split`):
// paths with spaces come back whole, a malformed line names file and line.
TEST(ImageSplit, PathsWithSpacesRoundTrip) {
  const std::string path = (std::filesystem::temp_directory_path() / "sceneglue_split_roundtrip.txt").string();
  ImageSplit split;
  split.train = {"/data/my photos/a 1.jpg", "/data/b.png"};
  split.validation = {"/data/held out/c  2.jpg"};
  WriteImageSplit(path, split);
  const ImageSplit read = ReadImageSplit(path);
  EXPECT_EQ(read.train, split.train);
  EXPECT_EQ(read.validation, split.validation);
  std::ofstream(path, std::ios::app) << "test /data/d.jpg\n";
  try {
    ReadImageSplit(path);
    FAIL() << "an unknown kind was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":4: expected 'train PATH' or 'val PATH'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sceneglue
