// COLMAP bridge: database schema and blobs, model files, camera models,
// pose conventions and intrinsics lists.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "geometry/rigid3d.h"
#include "scene/camera_models.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "scene/pixel_convention.h"
#include "tests/colmap_available.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

using testing::HaveColmap;

// table -> "name:type:notnull:pk" columns, from SQLite's own view of a file.
std::map<std::string, std::vector<std::string>> DescribeSchema(const std::string& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  std::map<std::string, std::vector<std::string>> schema;
  for (const char* table : {"cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries"}) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, (std::string("PRAGMA table_info(") + table + ");").c_str(), -1, &stmt, nullptr),
              SQLITE_OK);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      schema[table].push_back(std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 1))) + ":" +
                              reinterpret_cast<const char*>(sqlite3_column_text(stmt, 2)) + ":" +
                              std::to_string(sqlite3_column_int(stmt, 3)) + ":" +
                              std::to_string(sqlite3_column_int(stmt, 5)));
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return schema;
}

TEST(PairId, SwapsIdsAndInverts) {
  EXPECT_EQ(PairIdFromImageIds(1, 2), 1ull * kMaxNumImages + 2);
  EXPECT_EQ(PairIdFromImageIds(2, 1), PairIdFromImageIds(1, 2));
  EXPECT_TRUE(PairIdSwapsImages(7, 3));
  EXPECT_FALSE(PairIdSwapsImages(3, 7));
  std::mt19937 rng(3);
  std::uniform_int_distribution<uint32_t> id(1, kMaxNumImages - 1);
  for (int i = 0; i < 1000; ++i) {
    const uint32_t a = id(rng), b = id(rng);
    const auto [lo, hi] = ImageIdsFromPairId(PairIdFromImageIds(a, b));
    EXPECT_EQ(lo, std::min(a, b));
    EXPECT_EQ(hi, std::max(a, b));
  }
  EXPECT_THROW(PairIdFromImageIds(kMaxNumImages, 1), Error);
}

TEST(ColmapDatabase, SchemaEqualsColmap38) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("schema");
  const std::string ours = (dir / "ours.db").string(), theirs = (dir / "colmap.db").string();
  { ColmapDatabase db(ours); }
  ColmapRunner(ColmapRunnerOptions{}).Run("database_creator", {{"database_path", theirs}});
  const auto expected = DescribeSchema(theirs);
  ASSERT_EQ(expected.size(), 6u);
  EXPECT_EQ(DescribeSchema(ours), expected);
  // And we open COLMAP's file and add to it.
  ColmapDatabase db(theirs);
  const uint32_t camera = db.AddCamera(DefaultCamera(640, 480));
  EXPECT_EQ(db.AddImage("a.jpg", camera), 1u);
}

TEST(ColmapDatabase, RoundTripWithSwappedIds) {
  const fs::path dir = testing::ScratchDir("roundtrip");
  const std::string path = (dir / "db.db").string();
  ColmapDatabase db(path);
  Camera pinhole;
  pinhole.model_id = CameraModelByName("PINHOLE").id;
  pinhole.width = 640;
  pinhole.height = 480;
  pinhole.params = {500, 510, 320, 240};
  pinhole.prior_focal_length = true;
  const uint32_t c1 = db.AddCamera(pinhole);
  const uint32_t c2 = db.AddCamera(DefaultCamera(1024, 768));
  const uint32_t a = db.AddImage("dir/a.jpg", c1), b = db.AddImage("b.jpg", c2);
  EXPECT_EQ(db.AddImage("b.jpg", c2), b);  // idempotent
  EXPECT_THROW(db.AddImage("b.jpg", c1), Error);
  const auto cameras = db.ReadCameras();
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_TRUE(cameras[0] == pinhole);
  EXPECT_EQ(cameras[1].params, std::vector<double>({1.2 * 1024, 512, 384, 0}));

  KeypointBlob kp{2, {0.5f, 0.5f, 10.5f, 20.5f, 3.f, 4.f}};
  db.WriteKeypoints(a, kp);
  db.WriteKeypoints(a, kp);  // equal rewrite: no-op
  KeypointBlob other = kp;
  other.data[0] = 1.f;
  EXPECT_THROW(db.WriteKeypoints(a, other), Error);
  EXPECT_EQ(db.ReadKeypoints(a)->data, kp.data);
  EXPECT_FALSE(db.ReadKeypoints(b).has_value());

  // Matches written as (b, a) with b > a are stored swapped and read back in either order.
  const std::vector<FeatureMatch> b_to_a = {{0, 2}, {5, 1}};
  db.WriteMatches(b, a, b_to_a);
  EXPECT_EQ(*db.ReadMatches(b, a), b_to_a);
  EXPECT_EQ(*db.ReadMatches(a, b), (std::vector<FeatureMatch>{{2, 0}, {1, 5}}));
  EXPECT_EQ(db.ReadMatchPairIds(), std::vector<ImagePairId>{PairIdFromImageIds(a, b)});
  EXPECT_THROW(db.WriteMatches(a, b, {{0, 0}}), Error);
  db.WriteMatches(a, b, {{2, 0}, {1, 5}});  // same content, other order: no-op
  EXPECT_EQ(db.NumRows("matches"), 1u);

  TwoViewGeometry g;
  g.config = TwoViewConfig::kCalibrated;
  g.inlier_matches = b_to_a;
  g.F << 0, -1, 2, 1, 0, -3, -2, 3, 1;
  g.H = Eigen::Matrix3d::Identity() * 2;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 0)));
  g.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  g.tvec = Eigen::Vector3d(1, 0, 0);
  db.WriteTwoViewGeometry(b, a, g);
  const TwoViewGeometry same = *db.ReadTwoViewGeometry(b, a);
  EXPECT_EQ(same.inlier_matches, b_to_a);
  EXPECT_EQ(same.config, TwoViewConfig::kCalibrated);
  EXPECT_TRUE(same.F.isApprox(g.F));
  EXPECT_TRUE(same.H.isApprox(g.H));
  EXPECT_TRUE(same.qvec.isApprox(g.qvec));
  EXPECT_TRUE(same.tvec.isApprox(g.tvec));
  const TwoViewGeometry inverse = *db.ReadTwoViewGeometry(a, b);
  EXPECT_TRUE(inverse.F.isApprox(g.F.transpose()));
  EXPECT_TRUE(inverse.H.isApprox(g.H.inverse()));
  EXPECT_EQ(inverse.inlier_matches[0], (FeatureMatch{2, 0}));
  // The stored row is (min, max) = (a, b): COLMAP's orientation.
  EXPECT_TRUE(db.ReadTwoViewGeometry(a, b)->tvec.isApprox(-(q.conjugate() * g.tvec)));
  // Counts from the rows columns agree with the blobs.
  const std::map<ImagePairId, size_t> match_counts = db.ReadMatchCounts(), inlier_counts = db.ReadInlierCounts();
  ASSERT_EQ(match_counts.size(), 1u);
  EXPECT_EQ(match_counts.at(PairIdFromImageIds(a, b)), db.ReadMatches(a, b)->size());
  EXPECT_EQ(inlier_counts.at(PairIdFromImageIds(a, b)), b_to_a.size());
}

TEST(ColmapDatabase, TransactionRollsBackWhenNotCommitted) {
  const std::string path = (testing::ScratchDir("rollback") / "db.db").string();
  ColmapDatabase db(path);
  {
    ColmapDatabase::Transaction transaction(db);
    db.AddCamera(DefaultCamera(10, 10));
  }
  EXPECT_EQ(db.NumRows("cameras"), 0u);
}

// Another process holding the write lock briefly (COLMAP's GUI, a second
// importer) is waited for (SQLite's busy timeout), not reported as "not a
// COLMAP database".
TEST(ColmapDatabase, WaitsForABrieflyLockedDatabase) {
  const std::string path = (testing::ScratchDir("db_locked") / "database.db").string();
  Camera camera;
  camera.model_id = CameraModelByName("PINHOLE").id;
  camera.width = 64;
  camera.height = 48;
  camera.params = {60, 60, 32, 24};
  ColmapDatabase(path).AddCamera(camera);
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE;", nullptr, nullptr, nullptr), SQLITE_OK);
  std::thread release([other] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    sqlite3_exec(other, "COMMIT;", nullptr, nullptr, nullptr);
    sqlite3_close(other);
  });
  size_t cameras = 0;
  try {
    ColmapDatabase db(path);
    db.AddCamera(camera);
    cameras = db.ReadCameras().size();
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
  }
  release.join();
  EXPECT_EQ(cameras, 2u);
}

TEST(ColmapDatabase, RejectsOtherFilesWithAMessage) {
  const fs::path dir = testing::ScratchDir("bad_db");
  const std::string text = (dir / "notes.db").string();
  std::ofstream(text) << "this is not a database, just a text file that is long enough to have a header\n";
  try {
    ColmapDatabase db(text);
    FAIL() << "opened a text file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a COLMAP database"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("notes.db"), std::string::npos) << e.what();
  }
  // A SQLite file of something else.
  const std::string other = (dir / "other.db").string();
  sqlite3* raw = nullptr;
  sqlite3_open(other.c_str(), &raw);
  sqlite3_exec(raw, "CREATE TABLE people (name TEXT);", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  EXPECT_THROW(ColmapDatabase{other}, Error);
  // A COLMAP >= 3.10 database (pose_priors table).
  const std::string newer = (dir / "newer.db").string();
  { ColmapDatabase db(newer); }
  sqlite3_open(newer.c_str(), &raw);
  sqlite3_exec(raw, "CREATE TABLE pose_priors (image_id INTEGER);", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  try {
    ColmapDatabase db(newer);
    FAIL() << "opened a newer database";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("3.10"), std::string::npos) << e.what();
  }
}

Reconstruction RandomModel(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Reconstruction model;
  Camera camera = DefaultCamera(640, 480);
  camera.camera_id = 3;
  camera.params[3] = 0.01;
  model.cameras[3] = camera;
  for (uint32_t id = 1; id <= 4; ++id) {
    ModelImage image;
    image.image_id = id;
    image.name = "folder/img" + std::to_string(id) + ".jpg";
    image.camera_id = 3;
    image.cam_from_world =
        Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * id, Eigen::Vector3d(u(rng), u(rng), 1).normalized())),
                Eigen::Vector3d(u(rng), u(rng), 5 + u(rng)));
    model.images[id] = image;
  }
  for (uint64_t pid = 10; pid < 30; ++pid) {
    ModelPoint3D point;
    point.xyz = Eigen::Vector3d(u(rng), u(rng), u(rng));
    point.color[0] = static_cast<uint8_t>(pid);
    for (auto& [id, image] : model.images) {
      if ((pid + id) % 3 == 0) continue;
      const Eigen::Vector2d xy = ProjectToImage(camera, image.cam_from_world * point.xyz) + Eigen::Vector2d(0.25, -0.5);
      point.track.push_back({id, static_cast<uint32_t>(image.points2D.size())});
      image.points2D.push_back(xy);
      image.point3D_ids.push_back(pid);
    }
    point.error = 0.5590169943749474;  // |(0.25, -0.5)|
    model.points3D[pid] = point;
  }
  model.images[2].points2D.emplace_back(1.5, 2.5);  // an unobserved keypoint
  model.images[2].point3D_ids.push_back(kInvalidPoint3DId);
  return model;
}

void ExpectSameModel(const Reconstruction& a, const Reconstruction& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, camera] : a.cameras) EXPECT_EQ(camera.params, b.cameras.at(id).params);
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, image] : a.images) {
    const ModelImage& other = b.images.at(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_NEAR(RotationDifferenceDegrees(image.cam_from_world.rotation, other.cam_from_world.rotation), 0, 1e-6);
    EXPECT_TRUE(image.cam_from_world.translation.isApprox(other.cam_from_world.translation, 1e-14));
    EXPECT_EQ(image.points2D, other.points2D);
    EXPECT_EQ(image.point3D_ids, other.point3D_ids);
  }
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (const auto& [id, point] : a.points3D) {
    EXPECT_EQ(point.xyz, b.points3D.at(id).xyz);
    EXPECT_EQ(point.track.size(), b.points3D.at(id).track.size());
  }
}

TEST(ModelIO, BinaryAndTextRoundTrip) {
  const Reconstruction model = RandomModel(1);
  const fs::path dir = testing::ScratchDir("model_io");
  WriteModel(model, (dir / "bin").string(), ModelFormat::kBinary);
  WriteModel(model, (dir / "txt").string(), ModelFormat::kText);
  ExpectSameModel(model, ReadModel((dir / "bin").string()));
  ExpectSameModel(model, ReadModel((dir / "txt").string()));
  // Text written from a binary read equals the original text.
  WriteModel(ReadModel((dir / "bin").string()), (dir / "txt2").string(), ModelFormat::kText);
  for (const char* f : {"cameras.txt", "images.txt", "points3D.txt"}) {
    std::ifstream x(dir / "txt" / f), y(dir / "txt2" / f);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(x), {}), std::string(std::istreambuf_iterator<char>(y), {}))
        << f;
  }
}

TEST(ModelIO, TruncatedAndMalformedFilesNameTheFile) {
  const Reconstruction model = RandomModel(2);
  const fs::path dir = testing::ScratchDir("model_bad");
  WriteModel(model, (dir / "bin").string(), ModelFormat::kBinary);
  fs::resize_file(dir / "bin" / "points3D.bin", fs::file_size(dir / "bin" / "points3D.bin") - 5);
  try {
    ReadModel((dir / "bin").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("points3D.bin"), std::string::npos) << e.what();
  }
  WriteModel(model, (dir / "txt").string(), ModelFormat::kText);
  std::ofstream(dir / "txt" / "cameras.txt") << "# header\n3 SIMPLE_RADIAL 640 480 768 320 240\n";
  try {
    ReadModel((dir / "txt").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.txt:2"), std::string::npos) << e.what();
  }
}

TEST(ModelStatistics, CountsAndErrorsMatchTheGeometry) {
  const Reconstruction model = RandomModel(4);
  const ModelStatistics stats = ComputeModelStatistics(model);
  size_t observations = 0;
  for (const auto& [id, p] : model.points3D) observations += p.track.size();
  EXPECT_EQ(stats.num_registered_images, 4u);
  EXPECT_EQ(stats.num_points3D, 20u);
  EXPECT_EQ(stats.num_observations, observations);
  EXPECT_DOUBLE_EQ(stats.mean_track_length, observations / 20.0);
  EXPECT_NEAR(stats.mean_reprojection_error, 0.5590169943749474, 1e-12);
  EXPECT_NEAR(ComputeReprojectionError(model), 0.5590169943749474, 1e-9);
}

TEST(ModelStatistics, AgreeWithColmapModelAnalyzer) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const Reconstruction model = RandomModel(5);
  const fs::path dir = testing::ScratchDir("analyzer");
  WriteModel(model, dir.string(), ModelFormat::kBinary);
  const std::string text = ColmapRunner(ColmapRunnerOptions{}).Run("model_analyzer", {{"path", dir.string()}});
  const auto values = ParseModelAnalyzerOutput(text);
  const ModelStatistics stats = ComputeModelStatistics(model);
  ASSERT_TRUE(values.count("Registered images")) << text;
  EXPECT_EQ(values.at("Registered images"), stats.num_registered_images);
  EXPECT_EQ(values.at("Points"), stats.num_points3D);
  EXPECT_EQ(values.at("Observations"), stats.num_observations);
  EXPECT_NEAR(values.at("Mean track length"), stats.mean_track_length, 1e-5);
  EXPECT_NEAR(values.at("Mean reprojection error"), stats.mean_reprojection_error, 1e-5);
}

TEST(CameraModels, ProjectionAndUnprojectionRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const char* name : {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV"}) {
    Camera camera;
    camera.model_id = CameraModelByName(name).id;
    camera.width = 800;
    camera.height = 600;
    const std::map<std::string, std::vector<double>> params = {
        {"SIMPLE_PINHOLE", {700, 400, 300}},
        {"PINHOLE", {700, 720, 400, 300}},
        {"SIMPLE_RADIAL", {700, 400, 300, -0.08}},
        {"RADIAL", {700, 400, 300, -0.1, 0.02}},
        {"OPENCV", {700, 720, 400, 300, -0.1, 0.02, 0.001, -0.002}}};
    camera.params = params.at(name);
    camera.Check(name);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p(u(rng), u(rng), 1.0 + u(rng));
      const Eigen::Vector2d pixel = ProjectToImage(camera, p);
      const Eigen::Vector2d normalized = ImageToNormalized(camera, pixel);
      EXPECT_NEAR((normalized - p.hnormalized()).norm(), 0, 1e-9) << name;
    }
  }
  Camera bad = DefaultCamera(10, 10);
  bad.params.pop_back();
  EXPECT_THROW(bad.Check("bad"), Error);
  EXPECT_THROW(CameraModelByName("PINHOLEX"), Error);
}

TEST(Conventions, PixelQuaternionAndSimilarityRoundTrips) {
  const Eigen::Vector2d xy(12.25, -3.5);
  EXPECT_EQ(FromColmapPixel(ToColmapPixel(xy)), xy);
  EXPECT_EQ(ToColmapPixel(Eigen::Vector2d(0, 0)), Eigen::Vector2d(0.5, 0.5));
  const Eigen::Quaterniond q(Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()));
  const std::array<double, 4> wxyz = QuaternionToWxyz(q);
  EXPECT_EQ(wxyz[0], q.w());
  EXPECT_EQ(wxyz[1], q.x());
  EXPECT_NEAR(RotationDifferenceDegrees(QuaternionFromWxyz(wxyz), q), 0, 1e-9);

  const Rigid3d cam_from_world(q, Eigen::Vector3d(1, 2, 3));
  const Eigen::Vector3d p_in_world(0.3, -2, 4);
  EXPECT_TRUE((cam_from_world.Inverse() * (cam_from_world * p_in_world)).isApprox(p_in_world));
  EXPECT_TRUE((cam_from_world * CameraCenterInWorld(cam_from_world)).norm() < 1e-12);

  Sim3d truth;
  truth.scale = 2.5;
  truth.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 0, 1)));
  truth.translation = Eigen::Vector3d(-1, 4, 2);
  std::vector<Eigen::Vector3d> a, b;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int i = 0; i < 10; ++i) {
    a.emplace_back(u(rng), u(rng), u(rng));
    b.push_back(truth * a.back());
  }
  const Sim3d estimated = EstimateSim3d(a, b);
  EXPECT_NEAR(estimated.scale, truth.scale, 1e-9);
  EXPECT_NEAR(RotationDifferenceDegrees(estimated.rotation, truth.rotation), 0, 1e-6);
  EXPECT_TRUE(estimated.translation.isApprox(truth.translation, 1e-9));
  // A pose moved with the world still projects the moved point the same way (up to scale).
  const Rigid3d moved = truth.TransformPose(cam_from_world);
  EXPECT_TRUE((moved * (truth * p_in_world)).isApprox(truth.scale * (cam_from_world * p_in_world), 1e-9));
  EXPECT_THROW(EstimateSim3d({a[0], a[0], a[0]}, {b[0], b[1], b[2]}), Error);
}

TEST(IntrinsicsList, ReadsHlocQueryListsAndNamesBadLines) {
  const fs::path dir = testing::ScratchDir("intrinsics");
  const std::string path = (dir / "queries.txt").string();
  std::ofstream(path) << "# query list\nquery/day/a.jpg SIMPLE_RADIAL 1600 1200 1469.2 800 600 -0.0353\n\n"
                         "query/night/b.jpg PINHOLE 800 600 700 700 400 300\n";
  const auto cameras = ReadIntrinsicsList(path);
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras.at("query/day/a.jpg").params, std::vector<double>({1469.2, 800, 600, -0.0353}));
  WriteIntrinsicsList((dir / "copy.txt").string(), cameras);
  EXPECT_EQ(ReadIntrinsicsList((dir / "copy.txt").string()).at("query/night/b.jpg").params,
            cameras.at("query/night/b.jpg").params);
  const std::string bad = (dir / "bad.txt").string();
  std::ofstream(bad) << "a.jpg PINHOLE 800 600 700 700 400 300\nb.jpg SIMPLE_RADIAL 800 600 700 400 300\n";
  try {
    ReadIntrinsicsList(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("takes 4 parameters"), std::string::npos) << e.what();
  }
  std::ofstream(bad) << "a.jpg PINHOLE 800 600 700 seven 400 300\n";
  EXPECT_THROW(ReadIntrinsicsList(bad), Error);
}

TEST(ColmapRunner, ParsesVersionsAndReportsMissingBinaries) {
  EXPECT_EQ(ParseColmapVersion("COLMAP 3.8 -- Structure-from-Motion").ToString(), "3.8");
  EXPECT_TRUE(ParseColmapVersion("COLMAP 3.10.1 -- x").AtLeast(3, 9));
  EXPECT_FALSE(ParseColmapVersion("COLMAP 3.8 -- x").AtLeast(3, 9));
  EXPECT_THROW(ParseColmapVersion("nothing here"), Error);
  ColmapRunnerOptions options;
  options.binary = "/nonexistent/colmap";
  try {
    ColmapRunner runner(options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/colmap"), std::string::npos) << e.what();
  }
  if (!HaveColmap()) return;
  try {
    ColmapRunner(ColmapRunnerOptions{}).Run("mapper", {{"database_path", "/nonexistent/x.db"}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("colmap mapper failed"), std::string::npos) << e.what();
  }
}

// An abort is an OpenGL problem only for commands that can open a context;
// elsewhere (point_triangulator, mapper) it is a failed COLMAP check, quoted.
TEST(ColmapRunner, AbortsAreExplainedByTheCommandThatAborted) {
  const fs::path dir = testing::ScratchDir("colmap_abort");
  const fs::path fake = dir / "colmap";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "if [ \"$1\" = \"-h\" ]; then echo 'COLMAP 3.8 -- Structure-from-Motion'; exit 0; fi\n"
                         "echo 'F1216 point_triangulator.cc:120] Check failed: database.ExistsImageWithName(name)'\n"
                         "kill -ABRT $$\n";
  fs::permissions(fake, fs::perms::owner_all);
  ColmapRunnerOptions options;
  options.binary = fake.string();
  const ColmapRunner runner(options);
  auto message = [&](const std::string& command) {
    try {
      runner.Run(command, {{"database_path", "x.db"}});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string triangulator = message("point_triangulator");
  EXPECT_NE(triangulator.find("colmap point_triangulator failed with status 134"), std::string::npos) << triangulator;
  EXPECT_NE(triangulator.find("failed internal check"), std::string::npos) << triangulator;
  EXPECT_NE(triangulator.find("Check failed: database.ExistsImageWithName"), std::string::npos) << triangulator;
  EXPECT_EQ(triangulator.find("OpenGL"), std::string::npos) << triangulator;
  EXPECT_NE(message("matches_importer").find("OpenGL"), std::string::npos);
  EXPECT_NE(message("exhaustive_matcher").find("OpenGL"), std::string::npos);
}

}  // namespace
}  // namespace sceneglue
