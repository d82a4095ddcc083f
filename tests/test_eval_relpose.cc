// `sceneglue eval relpose` as a function: the raw matches of a pair file
// against a COLMAP database's verified inlier matches (`--database`, what the
// mapper gets) on a synthetic two-view scene with known outliers.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "colmap_bridge/database.h"
#include "eval/relpose_pairs.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "pipelines/eval_relpose.h"
#include "scene/pixel_convention.h"
#include "storage/h5_file.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

Camera Pinhole(uint32_t id) {
  Camera c;
  c.camera_id = id;
  c.model_id = CameraModelByName("PINHOLE").id;
  c.width = 800;
  c.height = 600;
  c.params = {700, 700, 400, 300};
  return c;
}

struct TwoViewCase {
  fs::path dir, pairs, features, matches, database;
  int inliers = 0, outliers = 0;
};

// 80 true correspondences and 40 random ones, all in matches.h5; the
// database's two-view geometry holds the 80 true ones.
TwoViewCase WriteTwoViewCase(const std::string& name) {
  TwoViewCase t;
  t.dir = testing::ScratchDir(name);
  t.inliers = 80, t.outliers = 40;
  Reconstruction model;
  model.cameras[1] = Pinhole(1);
  model.cameras[2] = Pinhole(2);
  ModelImage a, b;
  a.image_id = 1, a.name = "a.jpg", a.camera_id = 1;
  b.image_id = 2, b.name = "b.jpg", b.camera_id = 2;
  b.cam_from_world = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.1, 1, 0).normalized())),
                             Eigen::Vector3d(-1.0, 0.1, 0.2));
  model.images[1] = a;
  model.images[2] = b;
  t.pairs = t.dir / "gt_pairs.txt";
  WriteRelativePosePairs(t.pairs.string(), MakeRelativePosePairs(model, {}));

  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-3, 3), depth(6, 12), u(0, 1);
  ImageFeatures f0, f1;
  PairMatches m;
  TwoViewGeometry geometry;
  geometry.config = TwoViewConfig::kUncalibrated;
  auto add = [](ImageFeatures& f, const Eigen::Vector2d& p) {
    f.keypoints.push_back(static_cast<float>(p.x()));
    f.keypoints.push_back(static_cast<float>(p.y()));
    f.scores.push_back(1.0f);
    f.descriptors.insert(f.descriptors.end(), {1.0f, 0.0f});
  };
  while (static_cast<int>(f0.Size()) < t.inliers + t.outliers) {
    const Eigen::Vector3d p(xy(rng), xy(rng), depth(rng));
    const Eigen::Vector3d pa = a.cam_from_world * p, pb = b.cam_from_world * p;
    if (pa.z() <= 0 || pb.z() <= 0) continue;
    const Eigen::Vector2d xa = FromColmapPixel(ProjectToImage(model.cameras.at(1), pa));
    const Eigen::Vector2d xb = FromColmapPixel(ProjectToImage(model.cameras.at(2), pb));
    auto inside = [](const Eigen::Vector2d& x) { return x.x() >= 0 && x.y() >= 0 && x.x() < 799 && x.y() < 599; };
    if (!inside(xa) || !inside(xb)) continue;
    const bool inlier = static_cast<int>(f0.Size()) < t.inliers;
    add(f0, xa);
    add(f1, inlier ? xb : Eigen::Vector2d(u(rng) * 799, u(rng) * 599));
    const uint32_t k = static_cast<uint32_t>(f0.Size() - 1);
    m.matches0.push_back(static_cast<int32_t>(k));
    m.scores0.push_back(0.9f);
    if (inlier) geometry.inlier_matches.emplace_back(k, k);
  }
  for (ImageFeatures* f : {&f0, &f1}) f->width = 800, f->height = 600, f->descriptor_dim = 2;
  t.features = t.dir / "features.h5";
  t.matches = t.dir / "matches.h5";
  {
    H5File features(t.features.string(), H5Mode::kCreate);
    WriteImageFeatures(features, "a.jpg", f0, {});
    WriteImageFeatures(features, "b.jpg", f1, {});
    H5File matches(t.matches.string(), H5Mode::kCreate);
    WritePairMatches(matches, "a.jpg", "b.jpg", m);
  }
  t.database = t.dir / "database.db";
  ColmapDatabase db(t.database.string());
  const uint32_t camera = db.AddCamera(Pinhole(0));
  const uint32_t id_a = db.AddImage("a.jpg", camera), id_b = db.AddImage("b.jpg", camera);
  db.WriteTwoViewGeometry(id_a, id_b, geometry);
  return t;
}

nlohmann::json Evaluate(const TwoViewCase& t, bool from_database, const std::string& out_name) {
  EvalRelposeOptions o;
  o.pairs = t.pairs.string();
  o.features = t.features.string();
  (from_database ? o.database : o.matches) = (from_database ? t.database : t.matches).string();
  o.out = (t.dir / out_name).string();
  RunEvalRelpose(o);
  return nlohmann::json::parse(std::ifstream(o.out));
}

TEST(EvalRelpose, TheDatabaseGivesTheVerifiedInliersInsteadOfTheRawMatches) {
  const TwoViewCase t = WriteTwoViewCase("eval_relpose_database");
  const nlohmann::json raw = Evaluate(t, /*from_database=*/false, "raw.json");
  const nlohmann::json verified = Evaluate(t, /*from_database=*/true, "verified.json");
  EXPECT_DOUBLE_EQ(raw["matches_per_pair"].get<double>(), t.inliers + t.outliers);
  EXPECT_DOUBLE_EQ(verified["matches_per_pair"].get<double>(), t.inliers);
  EXPECT_NEAR(raw["precision"].get<double>(), 80.0 / 120.0, 0.05);  // a random match may land near its epipolar line
  EXPECT_DOUBLE_EQ(verified["precision"].get<double>(), 1.0);
  EXPECT_EQ(verified["database"], t.database.string());
  // Exact correspondences: the pose is found (AUC@5 near 1).
  EXPECT_GT(verified["auc"][0].get<double>(), 0.95);
}

// One pair: the rotation terciles hold 0 / 0 / 1 pairs (the widest third
// gets the remainder); under --min-stratum-pairs a stratum has no AUC, at 1
// the stratum is the whole.
TEST(EvalRelpose, StrataOfTheGtRotationAreReportedWithTheirCounts) {
  const TwoViewCase t = WriteTwoViewCase("eval_relpose_strata");
  const nlohmann::json whole = Evaluate(t, /*from_database=*/false, "strata.json");
  ASSERT_EQ(whole["strata"].size(), 3u);
  EXPECT_EQ(whole["strata"][2]["name"], "widest third");
  EXPECT_EQ(whole["strata"][2]["pairs"], 1);
  EXPECT_EQ(whole["strata"][0]["pairs"], 0);
  EXPECT_TRUE(whole["strata"][2]["auc"].is_null()) << "1 pair < 20";
  EXPECT_NEAR(whole["strata"][2]["lo"].get<double>(), 0.2 * 180 / M_PI, 1e-9) << "the GT rotation of the pair";
  EvalRelposeOptions o;
  o.pairs = t.pairs.string();
  o.features = t.features.string();
  o.matches = t.matches.string();
  o.min_stratum_pairs = 1;
  o.out = (t.dir / "strata1.json").string();
  RunEvalRelpose(o);
  const nlohmann::json one = nlohmann::json::parse(std::ifstream(o.out));
  EXPECT_EQ(one["strata"][2]["auc"], one["auc"]);
  EXPECT_DOUBLE_EQ(one["strata"][2]["matches_per_pair"].get<double>(), t.inliers + t.outliers);
  o.rotation_strata = 0;
  RunEvalRelpose(o);
  EXPECT_TRUE(nlohmann::json::parse(std::ifstream(o.out))["strata"].empty());
  o.overlap_model = (t.dir / "no_model").string();
  EXPECT_THROW(RunEvalRelpose(o), Error);
}

TEST(EvalRelpose, DatabaseErrorsNameTheFileAndTheImage) {
  const TwoViewCase t = WriteTwoViewCase("eval_relpose_database_errors");
  EvalRelposeOptions both;
  both.pairs = t.pairs.string();
  both.features = t.features.string();
  both.matches = t.matches.string();
  both.database = t.database.string();
  EXPECT_THROW(RunEvalRelpose(both), Error);  // one of --matches / --database
  const fs::path other = t.dir / "other.db";
  {
    ColmapDatabase db(other.string());
    db.AddImage("a.jpg", db.AddCamera(Pinhole(0)));
  }
  EvalRelposeOptions o = both;
  o.matches.clear();
  o.database = other.string();
  try {
    RunEvalRelpose(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other.db"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'b.jpg'"), std::string::npos) << e.what();
  }
  o.database = (t.dir / "missing.db").string();
  EXPECT_THROW(RunEvalRelpose(o), Error);
  EXPECT_FALSE(fs::exists(t.dir / "missing.db"));
}

}  // namespace
}  // namespace sceneglue
