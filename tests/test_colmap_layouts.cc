// COLMAP 3.10 / 3.12 / 4.x databases (built here from the CREATE statements
// of ../shared/reference/COLMAP_SCHEMAS.md, since Debian ships only 3.8):
// layout detection, `colmap-match` writing matches and two-view geometries in
// each layout while every other row, the schema and user_version stay
// byte-identical, refusals of what the SIFT model cannot match, `import
// --colmap-version`, and 3.12+ model files (rigs, frames).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "scene/model_io.h"
#include "tests/cli_runner.h"
#include "tests/colmap_available.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

constexpr int kNumSacreCoeurImages = 10;
constexpr size_t kNumSacreCoeurPairs = kNumSacreCoeurImages * (kNumSacreCoeurImages - 1) / 2;

// The statements, transcribed from the reference independently of
// colmap_bridge/database_layout.cc (shared parts first).
const char* kCommonTables = R"SQL(
CREATE TABLE cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, model INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB, prior_focal_length INTEGER NOT NULL);
CREATE TABLE images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, name TEXT NOT NULL UNIQUE, camera_id INTEGER NOT NULL, CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647), FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));
CREATE UNIQUE INDEX index_name ON images(name);
CREATE TABLE keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB);
CREATE TABLE two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL, F BLOB, E BLOB, H BLOB, qvec BLOB, tvec BLOB);
)SQL";
const char* kUntypedDescriptors =
    "CREATE TABLE descriptors (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, "
    "data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);";
const char* kTypedDescriptors =
    "CREATE TABLE descriptors (image_id INTEGER PRIMARY KEY NOT NULL, type INTEGER NOT NULL, rows INTEGER NOT NULL, "
    "cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);";
const char* kImagePosePriors =
    "CREATE TABLE pose_priors (image_id INTEGER PRIMARY KEY NOT NULL, position BLOB, coordinate_system INTEGER NOT "
    "NULL, position_covariance BLOB);";
const char* kDataPosePriors =
    "CREATE TABLE pose_priors (pose_prior_id INTEGER PRIMARY KEY NOT NULL, corr_data_id INTEGER NOT NULL, "
    "corr_sensor_id INTEGER NOT NULL, corr_sensor_type INTEGER NOT NULL, position BLOB, position_covariance BLOB, "
    "gravity BLOB, coordinate_system INTEGER NOT NULL); CREATE UNIQUE INDEX pose_prior_data_assignment ON "
    "pose_priors(corr_data_id, corr_sensor_id, corr_sensor_type);";
const char* kRigTables = R"SQL(
CREATE TABLE rigs (rig_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, ref_sensor_id INTEGER NOT NULL, ref_sensor_type INTEGER NOT NULL);
CREATE UNIQUE INDEX rig_ref_sensor_assignment ON rigs(ref_sensor_id, ref_sensor_type);
CREATE TABLE rig_sensors (rig_id INTEGER NOT NULL, sensor_id INTEGER NOT NULL, sensor_type INTEGER NOT NULL, sensor_from_rig BLOB, FOREIGN KEY(rig_id) REFERENCES rigs(rig_id) ON DELETE CASCADE);
CREATE UNIQUE INDEX rig_sensor_assignment ON rig_sensors(sensor_id, sensor_type);
CREATE TABLE frames (frame_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, rig_id INTEGER NOT NULL, FOREIGN KEY(rig_id) REFERENCES rigs(rig_id) ON DELETE CASCADE);
CREATE TABLE frame_data (frame_id INTEGER NOT NULL, data_id INTEGER NOT NULL, sensor_id INTEGER NOT NULL, sensor_type INTEGER NOT NULL, FOREIGN KEY(frame_id) REFERENCES frames(frame_id) ON DELETE CASCADE);
CREATE UNIQUE INDEX frame_sensor_assignment ON frame_data(data_id, sensor_type);
)SQL";

struct LayoutCase {
  const char* name;
  DatabaseLayout layout;
  int64_t user_version;
};
const LayoutCase kLayouts[] = {{"3.10", DatabaseLayout::kColmap310, 3900},
                               {"3.12", DatabaseLayout::kColmap312, 3900},
                               {"4.1", DatabaseLayout::kColmap4, 4010000}};

void Exec(sqlite3* db, const std::string& sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string text = message ? message : "";
  sqlite3_free(message);
  ASSERT_EQ(rc, SQLITE_OK) << text << "\n" << sql;
}

// Rows of every table as text (blobs in hex), the schema SQL and user_version.
std::map<std::string, std::vector<std::string>> Dump(const std::string& path) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  std::map<std::string, std::vector<std::string>> dump;
  std::vector<std::string> tables;
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "SELECT name, sql FROM sqlite_master ORDER BY name;", -1, &stmt, nullptr);
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    const std::string name = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    const unsigned char* sql = sqlite3_column_text(stmt, 1);
    dump["schema"].push_back(name + ": " + (sql ? reinterpret_cast<const char*>(sql) : ""));
    if (sql && std::string(reinterpret_cast<const char*>(sql)).rfind("CREATE TABLE", 0) == 0) tables.push_back(name);
  }
  sqlite3_finalize(stmt);
  sqlite3_prepare_v2(db, "PRAGMA user_version;", -1, &stmt, nullptr);
  sqlite3_step(stmt);
  dump["user_version"].push_back(std::to_string(sqlite3_column_int64(stmt, 0)));
  sqlite3_finalize(stmt);
  for (const std::string& table : tables) {
    sqlite3_prepare_v2(db, ("SELECT * FROM " + table + " ORDER BY rowid;").c_str(), -1, &stmt, nullptr);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      std::string row;
      for (int c = 0; c < sqlite3_column_count(stmt); ++c) {
        row += "|";
        const int type = sqlite3_column_type(stmt, c);
        if (type == SQLITE_NULL) {
          row += "NULL";
        } else if (type == SQLITE_BLOB) {
          const auto* bytes = static_cast<const unsigned char*>(sqlite3_column_blob(stmt, c));
          static const char* hex = "0123456789abcdef";
          row += "x";
          for (int i = 0; i < sqlite3_column_bytes(stmt, c); ++i) {
            row += hex[bytes[i] >> 4];
            row += hex[bytes[i] & 15];
          }
        } else {
          row += reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
        }
      }
      dump[table].push_back(row);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return dump;
}

// sacre_coeur's SIFT by `colmap feature_extractor` into a 3.8 database (once per `max_features`).
std::string ExtractedSacreCoeur(int max_features) {
  static std::map<int, std::string> cache;
  if (cache.count(max_features)) return cache[max_features];
  const fs::path dir = testing::ScratchDir("layouts_sift_" + std::to_string(max_features));
  const std::string db = (dir / "colmap38.db").string();
  ColmapRunner(ColmapRunnerOptions{})
      .Run("feature_extractor", {{"database_path", db},
                                 {"image_path", (testing::SharedDir() / "data/sacre_coeur/mapping").string()},
                                 {"SiftExtraction.use_gpu", "0"},
                                 {"SiftExtraction.max_num_features", std::to_string(max_features)}});
  return cache[max_features] = db;
}

// A database of `layout` holding the extracted cameras, images, keypoints
// and descriptors, the rig/frame rows a newer feature_extractor writes, and a
// pose prior (a row colmap-match must keep).
std::string BuildLayoutDatabase(const LayoutCase& c, const std::string& source, const fs::path& path) {
  fs::remove(path);
  sqlite3* db = nullptr;
  sqlite3_open(path.string().c_str(), &db);
  const bool frames = c.layout != DatabaseLayout::kColmap310;
  const bool v4 = c.layout == DatabaseLayout::kColmap4;
  std::string schema = std::string(frames ? kRigTables : "") + kCommonTables +
                       (v4 ? kTypedDescriptors : kUntypedDescriptors) + (v4 ? kDataPosePriors : kImagePosePriors);
  Exec(db, schema);
  Exec(db, "PRAGMA user_version = " + std::to_string(c.user_version) + ";");
  Exec(db, "ATTACH DATABASE '" + source + "' AS src;");
  Exec(db, "INSERT INTO cameras SELECT * FROM src.cameras;");
  Exec(db, "INSERT INTO images(image_id, name, camera_id) SELECT image_id, name, camera_id FROM src.images;");
  Exec(db, "INSERT INTO keypoints SELECT * FROM src.keypoints;");
  Exec(db, v4 ? "INSERT INTO descriptors SELECT image_id, 0, rows, cols, data FROM src.descriptors;"
              : "INSERT INTO descriptors SELECT * FROM src.descriptors;");
  if (frames) {
    Exec(db,
         "INSERT INTO rigs(rig_id, ref_sensor_id, ref_sensor_type) SELECT camera_id, camera_id, 0 FROM src.cameras;");
    Exec(db, "INSERT INTO frames(frame_id, rig_id) SELECT image_id, camera_id FROM src.images;");
    Exec(db, "INSERT INTO frame_data SELECT image_id, image_id, camera_id, 0 FROM src.images;");
  }
  Exec(db, v4 ? "INSERT INTO pose_priors VALUES(1, 1, 1, 0, x'00000000000000000000000000000000000000000000f03f', NULL, "
                "NULL, 1);"
              : "INSERT INTO pose_priors VALUES(1, x'00000000000000000000000000000000000000000000f03f', 1, NULL);");
  Exec(db, "DETACH DATABASE src;");
  sqlite3_close(db);
  return path.string();
}

void ExpectOnlyMatchTablesChanged(const std::map<std::string, std::vector<std::string>>& before,
                                  const std::map<std::string, std::vector<std::string>>& after) {
  for (const auto& [table, rows] : before) {
    if (table == "matches" || table == "two_view_geometries") continue;
    EXPECT_EQ(rows, after.at(table)) << "table " << table << " changed";
  }
  for (const auto& [table, rows] : after) {
    const bool match_table = table == "matches" || table == "two_view_geometries";
    EXPECT_TRUE(match_table || before.count(table) || rows.empty()) << "rows in a new table " << table;
  }
}

TEST(ColmapLayouts, DetectedFromTablesAndColumnsNotFromUserVersion) {
  if (!testing::HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH (needed to extract SIFT)";
  const std::string source = ExtractedSacreCoeur(256);
  const fs::path dir = testing::ScratchDir("layouts_detect");
  for (const LayoutCase& c : kLayouts) {
    const std::string path = BuildLayoutDatabase(c, source, dir / (std::string(c.name) + ".db"));
    ColmapDatabase database(path);
    EXPECT_EQ(database.Layout(), c.layout) << c.name;
    EXPECT_EQ(database.UserVersion(), c.user_version) << c.name;
    EXPECT_EQ(database.ReadImages().size(), static_cast<size_t>(kNumSacreCoeurImages));
    EXPECT_EQ(database.ReadDescriptorType(1), std::optional<int>(kDescriptorTypeSift));
    EXPECT_TRUE(database.ImagesWithoutFrames().empty()) << c.name;
  }
  // A newer 4.x minor (user_version 4020000) keeps the 4.x layout: not refused for its number.
  const std::string newer = BuildLayoutDatabase({"4.2", DatabaseLayout::kColmap4, 4020000}, source, dir / "4.2.db");
  EXPECT_EQ(ColmapDatabase(newer).Layout(), DatabaseLayout::kColmap4);
  EXPECT_EQ(ColmapDatabase(source).Layout(), DatabaseLayout::kColmap38);  // the installed COLMAP's own file
}

// The issue's acceptance case: 45 match rows and 45 two-view geometries in
// each layout, everything else byte-identical.
TEST(ColmapLayouts, ColmapMatchWritesOnlyMatchesAndGeometriesInEachLayout) {
  if (!testing::HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH (needed to extract SIFT)";
  const std::string source = ExtractedSacreCoeur(1024);
  const fs::path dir = testing::ScratchDir("layouts_match");
  for (const LayoutCase& c : kLayouts) {
    SCOPED_TRACE(c.name);
    const std::string path = BuildLayoutDatabase(c, source, dir / (std::string(c.name) + ".db"));
    const auto before = Dump(path);
    const auto r = RunCli("colmap-match --database_path " + path + " --exhaustive --matcher nn");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("our verifier"), std::string::npos) << r.output;  // never 3.8's matches_importer here
    const auto after = Dump(path);
    ExpectOnlyMatchTablesChanged(before, after);
    ASSERT_EQ(after.at("matches").size(), kNumSacreCoeurPairs);
    ASSERT_EQ(after.at("two_view_geometries").size(), kNumSacreCoeurPairs);
    ColmapDatabase database(path);
    size_t verified = 0;
    for (const ImagePairId id : database.ReadTwoViewGeometryPairIds()) {
      const auto [a, b] = ImageIdsFromPairId(id);
      verified += database.ReadTwoViewGeometry(a, b)->inlier_matches.size() >= 15;
    }
    EXPECT_GE(verified, kNumSacreCoeurPairs / 2);  // sacre_coeur's images overlap
    if (c.layout == DatabaseLayout::kColmap4) {
      // 4.x: unset matrices and poses are NULL, never 3.8's empty blobs.
      size_t nulls = 0;
      for (const std::string& row : after.at("two_view_geometries")) {
        std::vector<std::string> fields;
        std::stringstream in(row);
        for (std::string field; std::getline(in, field, '|');) fields.push_back(field);
        ASSERT_GE(fields.size(), 11u) << row;  // "" + pair_id rows cols data config F E H qvec tvec
        for (size_t k = 6; k <= 10; ++k) {
          EXPECT_NE(fields[k], "x") << "empty blob in column " << k << ": " << row;
          nulls += fields[k] == "NULL";
        }
      }
      EXPECT_GT(nulls, 0u);
    }
  }
}

TEST(ColmapLayouts, SceneGlueMatchesA4xDatabaseAtASmallKeypointBudget) {
  if (!testing::HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH (needed to extract SIFT)";
  const std::string path =
      BuildLayoutDatabase(kLayouts[2], ExtractedSacreCoeur(256), testing::ScratchDir("layouts_sceneglue") / "4.1.db");
  const auto before = Dump(path);
  const auto r = RunCli("colmap-match --database_path " + path + " --exhaustive --matcher sceneglue");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto after = Dump(path);
  ExpectOnlyMatchTablesChanged(before, after);
  EXPECT_EQ(after.at("matches").size(), kNumSacreCoeurPairs);
  EXPECT_EQ(after.at("two_view_geometries").size(), kNumSacreCoeurPairs);
}

TEST(ColmapLayouts, WhatCannotBeMatchedIsRefusedWithOneLine) {
  if (!testing::HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH (needed to extract SIFT)";
  const std::string source = ExtractedSacreCoeur(256);
  const fs::path dir = testing::ScratchDir("layouts_bad");
  auto expect_refusal = [&](const LayoutCase& c, const std::string& sql, const std::string& needle,
                            const std::string& extra = "") {
    const std::string path = BuildLayoutDatabase(c, source, dir / "bad.db");
    if (!sql.empty()) {
      sqlite3* db = nullptr;
      sqlite3_open(path.c_str(), &db);
      Exec(db, sql);
      sqlite3_close(db);
    }
    const auto before = Dump(path);
    const auto r = RunCli("colmap-match --database_path " + path + " --exhaustive --matcher nn" + extra);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("bad.db"), std::string::npos) << r.output;
    EXPECT_EQ(before, Dump(path)) << "a refused database was changed";
  };
  expect_refusal(kLayouts[1], "DELETE FROM frame_data WHERE data_id = 3;", "no frame_data row");
  expect_refusal(kLayouts[2], "UPDATE descriptors SET type = 2;", "ALIKED_N32");
  expect_refusal(kLayouts[2], "UPDATE descriptors SET type = 1 WHERE image_id = 4;", "mixed descriptor types");
  expect_refusal(kLayouts[2], "CREATE TABLE match_confidences (pair_id INTEGER, data BLOB);", "unknown table");
  expect_refusal(kLayouts[2], "", "cannot be verified by COLMAP 3.8", " --verification colmap");
}

TEST(ColmapLayouts, ImportWritesTheRequestedLayoutWithTrivialRigsAndFrames) {
  if (!testing::HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  // features.h5 / matches.h5 of two sacre_coeur images, by our own extractor.
  const fs::path dir = testing::ScratchDir("layouts_import");
  const std::string images = (testing::SharedDir() / "data/sacre_coeur/mapping").string();
  ASSERT_EQ(RunCli("extract --images " + images + " --max-keypoints 256 --out " + (dir / "f.h5").string()).exit_code,
            0);
  std::ofstream(dir / "pairs.txt") << "02928139_3448003521.jpg 03903474_1471484089.jpg\n"
                                      "03903474_1471484089.jpg 10265353_3838484249.jpg\n";
  ASSERT_EQ(RunCli("match --pairs " + (dir / "pairs.txt").string() + " --features " + (dir / "f.h5").string() +
                   " --matcher nn --ratio 0.8 --out " + (dir / "m.h5").string())
                .exit_code,
            0);
  const std::string args = " --features " + (dir / "f.h5").string() + " --matches " + (dir / "m.h5").string() +
                           " --pairs " + (dir / "pairs.txt").string();
  for (const std::string version : {"3.10", "3.12", "4"}) {
    SCOPED_TRACE(version);
    const std::string db = (dir / (version + ".db")).string();
    const auto r = RunCli("import --database " + db + " --colmap-version " + version + args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto first = Dump(db);
    ColmapDatabase database(db);
    EXPECT_EQ(database.Layout(), DatabaseFormatForColmapVersion(version).layout);
    EXPECT_EQ(database.UserVersion(), DatabaseFormatForColmapVersion(version).user_version);
    EXPECT_EQ(database.ReadImages().size(), 3u);
    EXPECT_EQ(database.NumRows("matches"), 2u);
    if (version != "3.10") {
      EXPECT_EQ(database.NumRows("frames"), 3u);
      EXPECT_EQ(database.NumRows("frame_data"), 3u);
      EXPECT_EQ(database.NumRows("rigs"), database.ReadCameras().size());
      EXPECT_TRUE(database.ImagesWithoutFrames().empty());
    }
    // Importing again adds nothing (idempotent in every layout).
    ASSERT_EQ(RunCli("import --database " + db + args).exit_code, 0);
    EXPECT_EQ(first, Dump(db));
  }
  // Without --colmap-version: the installed COLMAP's layout (3.8 on Debian 12).
  const std::string db = (dir / "default.db").string();
  ASSERT_EQ(RunCli("import --database " + db + args).exit_code, 0);
  EXPECT_EQ(ColmapDatabase(db).Layout(),
            DatabaseFormatForVersion(ColmapRunner(ColmapRunnerOptions{}).Version()).layout);
}

// A 3.12 model with trivial rigs and frames, read and written back.
Reconstruction ModelWithRigs() {
  Reconstruction model;
  Camera camera;
  camera.camera_id = 3;
  camera.model_id = CameraModelByName("SIMPLE_DIVISION").id;  // a model newer than 3.8
  camera.width = 640;
  camera.height = 480;
  camera.params = {500.5, 320.25, 240.125, -0.0625};
  model.cameras[3] = camera;
  for (uint32_t id : {5u, 9u}) {
    ModelImage image;
    image.image_id = id;
    image.name = "img" + std::to_string(id) + ".jpg";
    image.camera_id = 3;
    image.cam_from_world =
        Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * id, Eigen::Vector3d(1, 2, 3).normalized())),
                Eigen::Vector3d(0.1 * id, -0.3, 1.7));
    image.points2D = {{10.5, 20.25}, {30.125, 40.0}};
    image.point3D_ids = {kInvalidPoint3DId, kInvalidPoint3DId};
    model.images[id] = image;
  }
  AddTrivialRigsAndFrames(model);
  // A second sensor with a pose on the rig, to cover the full record.
  RigSensor imu;
  imu.sensor = {1, 7};
  imu.has_pose = true;
  imu.sensor_from_rig = Rigid3d(Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5), Eigen::Vector3d(0.01, 0.02, 0.03));
  model.rigs.at(3).sensors.push_back(imu);
  return model;
}

std::string FileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ColmapLayouts, Models312RoundTripByteIdenticallyInBinaryAndText) {
  const fs::path dir = testing::ScratchDir("layouts_model");
  const Reconstruction model = ModelWithRigs();
  for (const ModelFormat format : {ModelFormat::kBinary, ModelFormat::kText}) {
    const std::string ext = format == ModelFormat::kBinary ? ".bin" : ".txt";
    WriteModel(model, (dir / ("a" + ext)).string(), format);
    const Reconstruction back = ReadModel((dir / ("a" + ext)).string());
    ASSERT_EQ(back.rigs.size(), 1u);
    ASSERT_EQ(back.frames.size(), 2u);
    EXPECT_EQ(back.frames.at(9).data_ids.at(0).data_id, 9u);
    ASSERT_EQ(back.rigs.at(3).sensors.size(), 1u);
    EXPECT_TRUE(back.rigs.at(3).sensors[0].has_pose);
    EXPECT_EQ(back.cameras.at(3).params, model.cameras.at(3).params);
    WriteModel(back, (dir / ("b" + ext)).string(), format);
    for (const char* name : {"rigs", "frames", "cameras", "images", "points3D"}) {
      EXPECT_EQ(FileBytes(dir / ("a" + ext) / (name + ext)), FileBytes(dir / ("b" + ext) / (name + ext)))
          << name << ext;
    }
  }
  // Text rigs name sensor types as COLMAP does.
  EXPECT_NE(FileBytes(dir / "a.txt" / "rigs.txt").find("3 2 CAMERA 3 IMU 7 1 "), std::string::npos);
  // The 3.8 view of it has no rigs and frames; a 3.8 model writes no rigs.bin.
  const Reconstruction plain = WithoutRigsAndFrames(model);
  WriteModel(plain, (dir / "plain").string(), ModelFormat::kBinary);
  EXPECT_FALSE(fs::exists(dir / "plain" / "rigs.bin"));
  EXPECT_FALSE(ReadModel((dir / "plain").string()).HasRigsAndFrames());
}

TEST(ColmapLayouts, BrokenRigAndFrameFilesNameTheFile) {
  const fs::path dir = testing::ScratchDir("layouts_model_bad");
  WriteModel(ModelWithRigs(), (dir / "m").string(), ModelFormat::kBinary);
  fs::resize_file(dir / "m" / "frames.bin", fs::file_size(dir / "m" / "frames.bin") - 3);
  try {
    ReadModel((dir / "m").string());
    ADD_FAILURE() << "a truncated frames.bin was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frames.bin"), std::string::npos) << e.what();
  }
  fs::remove(dir / "m" / "frames.bin");
  try {
    ReadModel((dir / "m").string());
    ADD_FAILURE() << "rigs.bin without frames.bin was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frames.bin"), std::string::npos) << e.what();
  }
  WriteModel(ModelWithRigs(), (dir / "t").string(), ModelFormat::kText);
  std::ofstream(dir / "t" / "rigs.txt") << "# header\n3 2 CAMERA 3 LIDAR 7 0\n";
  try {
    ReadModel((dir / "t").string());
    ADD_FAILURE() << "an unknown sensor type was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rigs.txt:2"), std::string::npos) << e.what();
  }
  // Camera model ids beyond every known release are errors naming the file.
  WriteModel(ModelWithRigs(), (dir / "c").string(), ModelFormat::kBinary);
  {
    std::fstream f(dir / "c" / "cameras.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8 + 4);
    const int32_t bogus = 99;
    f.write(reinterpret_cast<const char*>(&bogus), sizeof(bogus));
  }
  try {
    ReadModel((dir / "c").string());
    ADD_FAILURE() << "camera model id 99 was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.bin"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sceneglue
