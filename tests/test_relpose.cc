// Relative-pose evaluation: GT pair files (SuperGlue's 38 columns) written
// from a model and read back, the essential-matrix estimate on exact and
// contaminated correspondences of a synthetic scene, epipolar precision, and
// the AUC summary over seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "eval/relative_pose_eval.h"
#include "eval/relpose_pairs.h"
#include "geometry/rigid3d.h"
#include "scene/pixel_convention.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

Camera PinholeCamera(uint32_t id, double f, double w, double h) {
  Camera c;
  c.camera_id = id;
  c.model_id = CameraModelByName("PINHOLE").id;
  c.width = static_cast<uint64_t>(w);
  c.height = static_cast<uint64_t>(h);
  c.params = {f, f * 1.01, w / 2 + 3.5, h / 2 - 2.25};
  return c;
}

// Two cameras looking at a cloud of points in front of both.
Reconstruction TwoViewModel() {
  Reconstruction model;
  model.cameras[1] = PinholeCamera(1, 800, 1024, 768);
  model.cameras[2] = PinholeCamera(2, 650, 800, 600);
  ModelImage a, b;
  a.image_id = 1;
  a.name = "a.jpg";
  a.camera_id = 1;
  b.image_id = 2;
  b.name = "sub/b.jpg";
  b.camera_id = 2;
  b.cam_from_world = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                             Eigen::Vector3d(-1.5, 0.2, 0.4));
  model.images[1] = a;
  model.images[2] = b;
  return model;
}

// Projects points into both views (project pixel convention, as features hold them).
PairCorrespondences Project(const Reconstruction& model, int count, double noise_px, double outlier_share,
                            uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-3, 3), depth(6, 12), unit(0, 1);
  std::normal_distribution<double> noise(0, noise_px);
  PairCorrespondences c;
  const ModelImage& a = model.images.at(1);
  const ModelImage& b = model.images.at(2);
  while (static_cast<int>(c.points0.size()) < count) {
    const Eigen::Vector3d p(xy(rng), xy(rng), depth(rng));
    const Eigen::Vector3d pa = a.cam_from_world * p, pb = b.cam_from_world * p;
    if (pa.z() <= 0 || pb.z() <= 0) continue;
    Eigen::Vector2d u = FromColmapPixel(ProjectToImage(model.cameras.at(1), pa));
    Eigen::Vector2d v = FromColmapPixel(ProjectToImage(model.cameras.at(2), pb));
    if (unit(rng) < outlier_share) v = Eigen::Vector2d(unit(rng) * 800, unit(rng) * 600);
    c.points0.push_back(u + Eigen::Vector2d(noise(rng), noise(rng)));
    c.points1.push_back(v + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  return c;
}

TEST(RelposePairs, FromModelRoundTripsThroughTheFileAndMapsCamera0IntoCamera1) {
  const Reconstruction model = TwoViewModel();
  const std::vector<RelativePosePair> pairs = MakeRelativePosePairs(model, {});
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].name0, "a.jpg");
  EXPECT_EQ(pairs[0].name1, "sub/b.jpg");
  EXPECT_DOUBLE_EQ(pairs[0].K1(0, 2), 400 + 3.5);
  // T_0to1 takes a point from camera 0's frame into camera 1's frame.
  const Eigen::Vector3d world(0.5, -0.3, 8);
  const Eigen::Vector3d in0 = model.images.at(1).cam_from_world * world;
  const Eigen::Vector3d in1 = model.images.at(2).cam_from_world * world;
  EXPECT_LT(((pairs[0].T_0to1 * in0.homogeneous()).head<3>() - in1).norm(), 1e-12);

  const fs::path path = testing::ScratchDir("relpose_pairs") / "gt.txt";
  WriteRelativePosePairs(path.string(), pairs);
  const std::vector<RelativePosePair> back = ReadRelativePosePairs(path.string());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].name1, "sub/b.jpg");
  EXPECT_EQ(back[0].K0, pairs[0].K0);  // full precision
  EXPECT_EQ(back[0].T_0to1, pairs[0].T_0to1);

  EXPECT_THROW(MakeRelativePosePairs(model, {{"a.jpg", "missing.jpg"}}), Error);
  Reconstruction distorted = model;
  distorted.cameras[1].model_id = CameraModelByName("SIMPLE_RADIAL").id;
  distorted.cameras[1].params = {800, 512, 384, 0.01};
  EXPECT_THROW(MakeRelativePosePairs(distorted, {}), Error);
}

TEST(RelposePairs, BadLinesAreRejectedWithFileAndLine) {
  const fs::path dir = testing::ScratchDir("relpose_bad");
  const Reconstruction model = TwoViewModel();
  const fs::path good = dir / "good.txt";
  WriteRelativePosePairs(good.string(), MakeRelativePosePairs(model, {}));
  std::string line;
  std::getline(std::ifstream(good), line);
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    const fs::path p = dir / "bad.txt";
    std::ofstream(p) << "# comment\n" << text << "\n";
    try {
      ReadRelativePosePairs(p.string());
      ADD_FAILURE() << "no error for: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.txt:2"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("a.jpg b.jpg 0 0 1 2 3", "expected 38 columns");
  expect_error(line.substr(0, line.rfind(' ')) + " x", "not a finite number");
  std::string rotated = line;
  rotated.replace(rotated.find(" 0 0 "), 5, " 1 0 ");
  expect_error(rotated, "rot0");
  std::string scaled = line;  // the last T entry (1) becomes 2: not rigid
  scaled.replace(scaled.rfind(' '), std::string::npos, " 2");
  expect_error(scaled, "not a rigid transform");
}

TEST(RelativePose, EpipolarDistanceInPixelsFollowsTheKeypointNoise) {
  const Reconstruction model = TwoViewModel();
  const RelativePosePair gt = MakeRelativePosePairs(model, {})[0];
  for (double d : EpipolarDistancesPx(Project(model, 100, 0.0, 0.0, 3), gt)) EXPECT_LT(d, 1e-6);
  // A point moved 2 px off its epipolar line, perpendicular to it, in image 1 only: the mean of 2 px and
  // image 0's distance (its point now off the line of the moved point).
  PairCorrespondences one = Project(model, 1, 0.0, 0.0, 4);
  const Eigen::Matrix3d e = CrossProductMatrix(gt.T_0to1.topRightCorner<3, 1>()) * gt.T_0to1.topLeftCorner<3, 3>();
  const Eigen::Vector2d c0 = ToColmapPixel(one.points0[0]);
  const Eigen::Vector3d x0((c0.x() - gt.K0(0, 2)) / gt.K0(0, 0), (c0.y() - gt.K0(1, 2)) / gt.K0(1, 1), 1);
  const Eigen::Vector3d line1 = gt.K1.inverse().transpose() * e * x0;  // in image 1's pixels
  one.points1[0] += 2.0 * line1.head<2>().normalized();
  const double distance = EpipolarDistancesPx(one, gt)[0];
  EXPECT_GT(distance, 1.0 + 0.05);
  EXPECT_LT(distance, 3.0);
  // Pixel noise: the pair's median distance of the correct matches doubles with the noise.
  RelativePoseEvalOptions options;
  options.seeds = {0};
  const PairPoseResult small = EvaluatePairPose(gt, 400, Project(model, 400, 0.25, 0.0, 5), options);
  const PairPoseResult large = EvaluatePairPose(gt, 400, Project(model, 400, 0.5, 0.0, 5), options);
  EXPECT_GT(small.median_epipolar_px, 0.1);
  EXPECT_LT(small.median_epipolar_px, 0.35);
  EXPECT_NEAR(large.median_epipolar_px / small.median_epipolar_px, 2.0, 0.3);
  const RelativePoseReport report = SummarizeRelativePose({small, large}, options);
  EXPECT_DOUBLE_EQ(report.median_epipolar_px, 0.5 * (small.median_epipolar_px + large.median_epipolar_px));
}

TEST(RelativePose, ExactAndContaminatedCorrespondencesRecoverThePose) {
  const Reconstruction model = TwoViewModel();
  const RelativePosePair gt = MakeRelativePosePairs(model, {})[0];
  RelativePoseEvalOptions options;
  // Exact correspondences: near-zero error for every seed, all correct.
  const PairCorrespondences exact = Project(model, 200, 0.0, 0.0, 1);
  const PairPoseResult r = EvaluatePairPose(gt, 500, exact, options);
  ASSERT_EQ(r.errors_deg.size(), 3u);
  for (double e : r.errors_deg) EXPECT_LT(e, 0.05);
  EXPECT_EQ(r.num_correct, 200u);
  EXPECT_DOUBLE_EQ(r.matching_score, 200.0 / 500.0);

  // 0.5 px noise and 40% outliers: still within 2 degrees; precision ~ 60%.
  const PairCorrespondences noisy = Project(model, 300, 0.5, 0.4, 2);
  const PairPoseResult n = EvaluatePairPose(gt, 300, noisy, options);
  for (double e : n.errors_deg) EXPECT_LT(e, 2.0);
  EXPECT_NEAR(n.precision, 0.6, 0.08);
  // Different seeds permute the RANSAC samples: the estimates differ slightly.
  EXPECT_NE(n.rotation_errors_deg[0], n.rotation_errors_deg[1]);

  // Too few matches: a failure (infinite error), not a crash.
  PairCorrespondences few = exact;
  few.points0.resize(4);
  few.points1.resize(4);
  const PairPoseResult f = EvaluatePairPose(gt, 500, few, options);
  EXPECT_TRUE(std::isinf(f.errors_deg[0]));

  const RelativePoseReport report = SummarizeRelativePose({r, f}, options);
  ASSERT_EQ(report.auc_mean.size(), 3u);
  // One perfect pair and one failure: AUC just under 1/2 at every threshold.
  for (double auc : report.auc_mean) EXPECT_NEAR(auc, 0.5, 0.01);
  EXPECT_GE(report.auc_mean[2], report.auc_mean[0]);
}

TEST(RelativePose, TheStandardErrorIsTheSeedsSpreadOverTheirCount) {
  RelativePoseEvalOptions options;
  options.seeds = {0, 1, 2};
  PairPoseResult p;
  p.name0 = "a", p.name1 = "b";
  // Found twice, failed once: per seed AUC 1, 0, 1 at every threshold.
  p.errors_deg = {0.0, std::numeric_limits<double>::infinity(), 0.0};
  const RelativePoseReport report = SummarizeRelativePose({p}, options);
  ASSERT_EQ(report.auc_standard_error.size(), options.auc_thresholds_deg.size());
  for (size_t t = 0; t < report.auc_mean.size(); ++t) {
    EXPECT_NEAR(report.auc_mean[t], 2.0 / 3.0, 1e-12);
    EXPECT_NEAR(report.auc_standard_error[t], std::sqrt(1.0 / 3.0) / std::sqrt(3.0), 1e-12);  // sd 1/sqrt(3)
  }
  options.seeds = {0};
  p.errors_deg = {0.0};
  EXPECT_EQ(SummarizeRelativePose({p}, options).auc_standard_error[0], 0.0);
}

TEST(RelativePose, ErrorsAreAnglesAndIgnoreTheSignOfT) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(RotationErrorDeg(r, Eigen::Matrix3d::Identity()), 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(TranslationDirectionErrorDeg(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-2, 0, 0)), 0.0, 1e-9);
  EXPECT_NEAR(TranslationDirectionErrorDeg(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 3, 0)), 90.0, 1e-9);
  EXPECT_DOUBLE_EQ(TranslationDirectionErrorDeg(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero()), 0.0);
  RelativePoseEvalOptions bad;
  bad.seeds.clear();
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace sceneglue
