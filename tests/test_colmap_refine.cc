// `colmap-match --refine` underneath: keypoint refinement on a COLMAP database
// (pipelines/colmap_refine.h). A rendered scene with exact geometry is written
// as a database (perturbed keypoints, the tracks as verified inlier matches);
// the refined copy must hold the keypoints RefineKeypoints gives on the same
// input, close to the true projections, and leave the original untouched; in
// place, the extracted keypoints stay restorable byte for byte.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "colmap_bridge/database.h"
#include "pairs/pair_file.h"
#include "pipelines/colmap_refine.h"
#include "pipelines/verify.h"
#include "refine_scene.h"
#include "scene/camera_models.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using testing::Errors;
using testing::kViews;
using testing::Quantile;
using testing::RefineScene;

constexpr int kColmapCols = 4;  // x, y, scale, orientation

KeypointBlob ToBlob(const ImageFeatures& f) {
  KeypointBlob blob;
  blob.cols = kColmapCols;
  for (size_t k = 0; k < f.Size(); ++k) {
    const Eigen::Vector2d xy = ToColmapPixel({f.keypoints[2 * k], f.keypoints[2 * k + 1]});
    blob.data.insert(blob.data.end(),
                     {static_cast<float>(xy.x()), static_cast<float>(xy.y()), f.scales[k], f.orientations[k]});
  }
  return blob;
}

std::vector<ImageFeatures> ReadBack(const std::string& path, const std::vector<ImageFeatures>& like) {
  ColmapDatabase db(path);
  std::vector<ImageFeatures> out = like;
  for (int v = 0; v < kViews; ++v) {
    const KeypointBlob blob = *db.ReadKeypoints(v + 1);
    EXPECT_EQ(blob.cols, static_cast<uint32_t>(kColmapCols));
    for (size_t k = 0; k < blob.Size(); ++k) {
      const Eigen::Vector2d xy = FromColmapPixel({blob.data[k * blob.cols], blob.data[k * blob.cols + 1]});
      out[v].keypoints[2 * k] = static_cast<float>(xy.x());
      out[v].keypoints[2 * k + 1] = static_cast<float>(xy.y());
      EXPECT_EQ(blob.data[k * blob.cols + 2], like[v].scales[k]) << "the shape columns stay";
    }
  }
  return out;
}

// The scene as images on disk and a database: image v has id v + 1.
std::string WriteSceneDatabase(const RefineScene& s, const fs::path& dir) {
  fs::create_directories(dir / "images");
  const std::string path = (dir / "scene.db").string();
  ColmapDatabase db(path);
  const uint32_t camera = db.AddCamera(DefaultCamera(s.images[0].cols, s.images[0].rows));
  for (int v = 0; v < kViews; ++v) {
    const std::string name = "view" + std::to_string(v) + ".png";
    cv::imwrite((dir / "images" / name).string(), s.images[v]);
    db.AddImage(name, camera, v + 1);
    db.WriteKeypoints(v + 1, ToBlob(s.perturbed[v]));
  }
  for (int a = 0; a < kViews; ++a) {
    for (int b = a + 1; b < kViews; ++b) {
      TwoViewGeometry g;
      g.config = TwoViewConfig::kCalibrated;
      for (size_t t = 0; t < s.tracks.size(); ++t) g.inlier_matches.emplace_back(t, t);  // keypoint t is track t
      db.WriteMatches(a + 1, b + 1, g.inlier_matches);
      db.WriteTwoViewGeometry(a + 1, b + 1, g);
    }
  }
  return path;
}

TEST(ColmapRefine, RefinedCopyHoldsTheRefinerResultAndTheOriginalIsUntouched) {
  const RefineScene s = testing::MakeRefineScene(3);
  ASSERT_GE(s.tracks.size(), 60u);
  const fs::path dir = testing::ScratchDir("colmap_refine_copy");
  const std::string db = WriteSceneDatabase(s, dir);
  ColmapRefineOptions o;
  o.database_path = db;
  o.image_path = (dir / "images").string();
  const ColmapRefineSummary summary = RefineDatabaseKeypoints(o);
  EXPECT_EQ(summary.database_path, (dir / "scene.refined.db").string());
  EXPECT_EQ(summary.num_images, static_cast<size_t>(kViews));
  EXPECT_EQ(summary.num_pairs, 3u);

  // The same refinement straight on the features and tracks (the database's
  // features have uniform scores: the anchor is the first observation, view 0).
  std::vector<ImageFeatures> expected = s.perturbed;
  for (ImageFeatures& f : expected) std::fill(f.scores.begin(), f.scores.end(), 1.0f);
  std::vector<Track> tracks = s.tracks;
  RefineKeypoints(s.images, expected, tracks, o.refinement);
  const std::vector<ImageFeatures> refined = ReadBack(summary.database_path, s.perturbed);
  for (int v = 0; v < kViews; ++v) {
    for (size_t k = 0; k < 2 * refined[v].Size(); ++k) {
      ASSERT_NEAR(refined[v].keypoints[k], expected[v].keypoints[k], 1e-3) << "view " << v << " value " << k;
    }
  }
  EXPECT_LE(Quantile(Errors(s, refined), 0.5), 0.2);
  EXPECT_GT(Quantile(Errors(s, s.perturbed), 0.5), 1.0);
  ColmapDatabase input(db);
  for (int v = 0; v < kViews; ++v)
    EXPECT_EQ(input.ReadKeypoints(v + 1)->data, ToBlob(s.perturbed[v]).data) << "the input stays";
  EXPECT_FALSE(input.HasSavedKeypoints());
}

// The scene's database as extracted and its refined copy, both with every
// track an inlier of every pair, and the pair list to verify them again with
// `ours` at 0.5 px (share: keep_previous_below_share).
struct ReverificationCase {
  RefineScene scene;
  std::string extracted, refined, pairs;
  VerifySummary Reverify(const std::string& database, double share) const {
    VerifyOptions v;
    v.database = database;
    v.pairs_file = pairs;
    v.method = VerificationMethod::kOurs;
    v.thresholds.max_error = 0.5;
    v.thresholds.min_num_inliers = 8;
    v.replace_existing = true;
    v.keep_previous_below_share = share;
    return RunVerify(v, nullptr);
  }
};

ReverificationCase MakeReverificationCase(const std::string& scratch) {
  ReverificationCase c{testing::MakeRefineScene(7), "", "", ""};
  const fs::path dir = testing::ScratchDir(scratch);
  c.extracted = WriteSceneDatabase(c.scene, dir);
  ColmapRefineOptions o;
  o.database_path = c.extracted;
  o.image_path = (dir / "images").string();
  c.refined = RefineDatabaseKeypoints(o).database_path;
  c.pairs = (dir / "pairs.txt").string();
  WritePairsFile(c.pairs, {{"view0.png", "view1.png"}, {"view0.png", "view2.png"}, {"view1.png", "view2.png"}});
  return c;
}

// The verification after refinement (`colmap-match --refine`, `sfm --refine`):
// it replaces the stored geometries, and at a max error below the
// perturbation the refined keypoints keep far more of their correspondences
// than the extracted ones.
TEST(ColmapRefine, ReverificationAtTheRefinedPrecisionKeepsTheRefinedCorrespondences) {
  const ReverificationCase c = MakeReverificationCase("colmap_refine_reverify");
  const size_t written = 3 * c.scene.tracks.size();  // every track an inlier of every pair, as written
  const size_t extracted = c.Reverify(c.extracted, 0).inliers, moved = c.Reverify(c.refined, 0).inliers;
  EXPECT_LT(extracted, written / 2) << "keypoints perturbed by up to 2 px fail a 0.5 px test";
  EXPECT_GT(moved, written * 3 / 4) << "refined keypoints pass it";
  EXPECT_GT(moved, 2 * extracted);
}

// keep_previous_below_share: a pair the re-verification leaves with less than
// that share of its inliers keeps its first geometry, bit for bit; pairs that
// keep enough take the new one.
TEST(ColmapRefine, APairThatReverificationGutsKeepsItsFirstGeometry) {
  const ReverificationCase c = MakeReverificationCase("colmap_refine_keep_first");
  const std::vector<FeatureMatch> first = ColmapDatabase(c.extracted).ReadTwoViewGeometry(1, 2)->inlier_matches;
  const size_t written = 3 * c.scene.tracks.size();
  const VerifySummary extracted = c.Reverify(c.extracted, 0.5);  // 2 px perturbations: each pair keeps < half
  EXPECT_EQ(extracted.kept_previous, 3u);
  EXPECT_EQ(extracted.inliers, written);
  EXPECT_EQ(ColmapDatabase(c.extracted).ReadTwoViewGeometry(1, 2)->inlier_matches, first);
  const VerifySummary moved = c.Reverify(c.refined, 0.5);
  EXPECT_EQ(moved.kept_previous, 0u);
  EXPECT_GT(moved.inliers, written * 3 / 4);
  EXPECT_LT(moved.inliers, written) << "the new geometries, not the first ones";
  VerifyOptions bad;
  bad.database = c.extracted;
  bad.pairs_file = c.pairs;
  bad.keep_previous_below_share = 1.5;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(ColmapRefine, InPlaceKeepsTheExtractedKeypointsRestorable) {
  const RefineScene s = testing::MakeRefineScene(5);
  const fs::path dir = testing::ScratchDir("colmap_refine_in_place");
  const std::string db = WriteSceneDatabase(s, dir);
  const KeypointBlob extracted = *ColmapDatabase(db).ReadKeypoints(2);
  ColmapRefineOptions o;
  o.database_path = db;
  o.image_path = (dir / "images").string();
  o.in_place = true;
  EXPECT_EQ(RefineDatabaseKeypoints(o).database_path, db);
  EXPECT_NE(ColmapDatabase(db).ReadKeypoints(2)->data, extracted.data) << "refined in place";
  RefineDatabaseKeypoints(o);  // a second refinement keeps the first copy
  EXPECT_EQ(RestoreDatabaseKeypoints(db), static_cast<size_t>(kViews));
  ColmapDatabase restored(db);
  EXPECT_EQ(restored.ReadKeypoints(2)->data, extracted.data) << "the extracted keypoints, bit for bit";
  EXPECT_FALSE(restored.HasSavedKeypoints());
  EXPECT_EQ(RestoreDatabaseKeypoints(db), 0u) << "nothing left to restore";
}

TEST(ColmapRefine, FailuresNameTheInputAndLeaveNoHalfWrittenCopy) {
  const RefineScene s = testing::MakeRefineScene(3);
  const fs::path dir = testing::ScratchDir("colmap_refine_errors");
  const std::string db = WriteSceneDatabase(s, dir);
  fs::remove(dir / "images" / "view2.png");
  ColmapRefineOptions o;
  o.database_path = db;
  o.image_path = (dir / "images").string();
  try {
    RefineDatabaseKeypoints(o);
    ADD_FAILURE() << "a missing image must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("view2.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "scene.refined.db"));
  EXPECT_FALSE(fs::exists(dir / "scene.refined.db.tmp"));
  o.in_place = true;
  o.output_path = (dir / "other.db").string();
  EXPECT_THROW(o.Check(), Error) << "a copy and in place at once";
}

}  // namespace
}  // namespace sceneglue
