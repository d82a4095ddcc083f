// `sceneglue sfm`, `import` and `pairs` end to end on a rendered scene with
// known cameras: COLMAP accepts our databases, the models match the GT, a
// kill during import resumes to the same database, bad inputs fail clearly.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "colmap_bridge/colmap_runner.h"
#include "eval/model_alignment.h"
#include "pairs/pair_file.h"
#include "scene/model_io.h"
#include "synthetic/synthetic_dataset.h"
#include "tests/cli_runner.h"
#include "tests/colmap_available.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

constexpr int kNumImages = 6;

using testing::HaveColmap;

// One rendered dataset shared by the tests of this process.
const SyntheticDataset& Dataset() {
  static const SyntheticDataset dataset = [] {
    SyntheticDatasetOptions options;
    options.num_images = kNumImages;
    options.arc_degrees = 60;
    return WriteSyntheticDataset(options, (testing::ScratchDir("sfm_scene") / "scene").string());
  }();
  return dataset;
}

std::string Intrinsics() { return (fs::path(Dataset().mapping_dir).parent_path() / "mapping_intrinsics.txt").string(); }

std::string SfmArgs(const fs::path& ws, const std::string& extra) {
  return "sfm --images " + Dataset().mapping_dir + " --out " + ws.string() + " --camera-mode single --intrinsics " +
         Intrinsics() + " --fixed-intrinsics --max-keypoints 1024 " + extra;
}

void ExpectModelMatchesGroundTruth(const fs::path& ws) {
  std::ifstream file(ws / "summary.json");
  ASSERT_TRUE(file) << "no summary.json in " << ws;
  const nlohmann::json summary = nlohmann::json::parse(file);
  const std::string best = summary.at("best_model");
  ASSERT_FALSE(best.empty());
  const Reconstruction model = ReadModel(best);
  EXPECT_EQ(model.images.size(), static_cast<size_t>(kNumImages));
  EXPECT_GT(model.points3D.size(), 100u);
  const ModelAlignment alignment = AlignModelToGroundTruth(model, Dataset().mapping_poses);
  EXPECT_LT(alignment.max_position_error, 0.01 * Dataset().extent);
  EXPECT_LT(alignment.max_rotation_error_deg, 1.0);
}

TEST(SfmCli, ReconstructsTheRenderedSceneWithEachMatcherVerifierAndMapper) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("sfm_matchers");
  // The first runs the defaults (refinement on: eight stages); the others map the keypoints as extracted.
  for (const std::string extra :
       {"--matcher nn", "--matcher sceneglue --no-refine", "--matcher nn --verification ours --no-refine",
        "--matcher nn --mapper hierarchical --no-refine"}) {
    SCOPED_TRACE(extra);
    const fs::path ws = dir / std::to_string(std::hash<std::string>{}(extra));
    const bool refined = extra.find("--no-refine") == std::string::npos;
    const std::string mapper = refined ? "[8/8] mapper" : "[6/6] mapper";
    const auto r = RunCli(SfmArgs(ws, extra));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(mapper), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("[6/8] refine") != std::string::npos, refined) << r.output;
    EXPECT_EQ(fs::exists(ws / "features_refined.h5"), refined);
    ExpectModelMatchesGroundTruth(ws);
    // A rerun skips every completed stage and changes nothing.
    const auto again = RunCli(SfmArgs(ws, extra));
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find(mapper + " (skipped: already complete)"), std::string::npos) << again.output;
  }
}

// One integer from a query on the database.
int64_t QueryInt(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
  const int64_t value = sqlite3_step(stmt) == SQLITE_ROW ? sqlite3_column_int64(stmt, 0) : -1;
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return value;
}

TEST(SfmCli, RefineRunsOnVerifiedMatchesAndKeepsTheExtractedKeypointsRestorable) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path ws = testing::ScratchDir("sfm_refine") / "ws";
  const auto r = RunCli(SfmArgs(ws, "--matcher nn --refine"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // match -> verify -> refine -> verify again at the refined precision -> mapper
  const size_t verification = r.output.find("[5/8] verification"), refine = r.output.find("[6/8] refine"),
               reverification = r.output.find("[7/8] re-verification"), mapper = r.output.find("[8/8] mapper");
  ASSERT_NE(refine, std::string::npos) << r.output;
  ASSERT_NE(reverification, std::string::npos) << r.output;
  EXPECT_LT(verification, refine);
  EXPECT_LT(refine, reverification);
  EXPECT_LT(reverification, mapper);
  EXPECT_NE(r.output.find("verified again on the refined keypoints at 0.7 px"), std::string::npos) << r.output;
  ExpectModelMatchesGroundTruth(ws);
  EXPECT_TRUE(fs::exists(ws / "features_refined.h5"));
  // The mapper read the refined keypoints; the extracted ones are kept beside them.
  const fs::path db = ws / "database.db";
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM sceneglue_unrefined_keypoints"), kNumImages);
  EXPECT_GT(QueryInt(db,
                     "SELECT COUNT(*) FROM keypoints k JOIN sceneglue_unrefined_keypoints u "
                     "ON k.image_id = u.image_id WHERE k.data != u.data"),
            0);
  EXPECT_EQ(QueryInt(db,
                     "SELECT COUNT(*) FROM keypoints k JOIN sceneglue_unrefined_keypoints u "
                     "ON k.image_id = u.image_id WHERE k.rows != u.rows"),
            0);
  const auto again = RunCli(SfmArgs(ws, "--matcher nn --refine"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("[6/8] refine (skipped: already complete)"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("[7/8] re-verification (skipped"), std::string::npos) << again.output;
}

// Every row of the tables our import writes, as text (blobs as bytes).
std::string DumpDatabase(const fs::path& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  std::string dump;
  for (const char* sql : {"SELECT * FROM cameras ORDER BY camera_id", "SELECT * FROM images ORDER BY image_id",
                          "SELECT * FROM keypoints ORDER BY image_id", "SELECT * FROM matches ORDER BY pair_id",
                          "SELECT * FROM two_view_geometries ORDER BY pair_id"}) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr), SQLITE_OK);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(stmt); ++c) {
        const void* blob = sqlite3_column_blob(stmt, c);
        dump.append(static_cast<const char*>(blob ? blob : ""), sqlite3_column_bytes(stmt, c));
        dump += '|';
      }
      dump += '\n';
    }
    sqlite3_finalize(stmt);
    dump += "--\n";
  }
  sqlite3_close(db);
  return dump;
}

TEST(SfmCli, DemoRunsTheMainJobAndReportsCameraErrors) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("sfm_demo");
  const auto r = RunCli("demo --out " + dir.string() + " --num-images 8 --num-queries 2 --matcher nn");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("registered images  8/8"), std::string::npos) << r.output;
  std::ifstream file(dir / "demo_report.json");
  const nlohmann::json report = nlohmann::json::parse(file);
  EXPECT_EQ(report.at("registered_images"), 8);
  EXPECT_LT(report.at("max_position_error_m").get<double>(), 0.01 * report.at("scene_extent_m").get<double>());
  EXPECT_LT(report.at("max_rotation_error_deg").get<double>(), 1.0);
  EXPECT_EQ(report.at("query_recall_aachen")[0].get<double>(), 1.0);
}

TEST(SfmCli, KillDuringImportResumesToTheSameDatabase) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("sfm_kill");
  const std::string extra = "--matcher nn --verification ours --import-batch-size 3 --no-refine";
  const auto clean = RunCli(SfmArgs(dir / "clean", extra));
  ASSERT_EQ(clean.exit_code, 0) << clean.output;

  const auto killed = RunCli(SfmArgs(dir / "killed", extra), "SCENEGLUE_TEST_ABORT_IMPORT_AFTER=2");
  ASSERT_NE(killed.exit_code, 0) << killed.output;
  ASSERT_TRUE(fs::exists(dir / "killed" / "database.db"));
  EXPECT_NE(DumpDatabase(dir / "killed" / "database.db"), DumpDatabase(dir / "clean" / "database.db"));
  EXPECT_FALSE(fs::exists(dir / "killed" / "sparse"));

  const auto resumed = RunCli(SfmArgs(dir / "killed", extra));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("[3/6] matches"), std::string::npos);
  EXPECT_EQ(DumpDatabase(dir / "killed" / "database.db"), DumpDatabase(dir / "clean" / "database.db"));
  ExpectModelMatchesGroundTruth(dir / "killed");
}

TEST(SfmCli, ImportIntoAColmapCreatedDatabaseThenColmapMaps) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("sfm_import");
  const std::string features = (dir / "features.h5").string(), matches = (dir / "matches.h5").string();
  const std::string pairs = (dir / "pairs.txt").string(), db = (dir / "colmap.db").string();
  ASSERT_EQ(RunCli("extract --images " + Dataset().mapping_dir + " --max-keypoints 1024 --out " + features).exit_code,
            0);
  const auto p = RunCli("pairs exhaustive --images " + Dataset().mapping_dir + " --out " + pairs);
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_EQ(ReadPairsFile(pairs).size(), static_cast<size_t>(kNumImages * (kNumImages - 1) / 2));
  ASSERT_EQ(RunCli("match --matcher nn --ratio 0.8 --pairs " + pairs + " --features " + features + " --out " + matches)
                .exit_code,
            0);
  const ColmapRunner colmap{ColmapRunnerOptions{}};
  colmap.Run("database_creator", {{"database_path", db}});
  const auto imported = RunCli("import --database " + db + " --features " + features + " --matches " + matches +
                               " --pairs " + pairs + " --camera-mode single --intrinsics " + Intrinsics());
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  // Importing again is a no-op, not a duplicate.
  ASSERT_EQ(RunCli("import --database " + db + " --features " + features + " --matches " + matches + " --pairs " +
                   pairs + " --camera-mode single --intrinsics " + Intrinsics())
                .exit_code,
            0);
  colmap.VerifyMatches(db, pairs, ColmapVerificationOptions{});
  fs::create_directories(dir / "sparse");
  colmap.Map(db, Dataset().mapping_dir, (dir / "sparse").string(),
             {{"Mapper.ba_refine_focal_length", "0"}, {"Mapper.ba_refine_extra_params", "0"}});
  const Reconstruction model = ReadModel((dir / "sparse" / "0").string());
  EXPECT_EQ(model.images.size(), static_cast<size_t>(kNumImages));

  // Pairs from the model: covisibility and poses.
  const auto covis = RunCli("pairs covisibility --model " + (dir / "sparse" / "0").string() +
                            " --num-matched 2 --out " + (dir / "covis.txt").string());
  ASSERT_EQ(covis.exit_code, 0) << covis.output;
  const auto covis_pairs = ReadPairsFile((dir / "covis.txt").string());
  EXPECT_GE(covis_pairs.size(), static_cast<size_t>(kNumImages));
  EXPECT_LE(covis_pairs.size(), static_cast<size_t>(2 * kNumImages));
  ASSERT_EQ(RunCli("pairs poses --model " + (dir / "sparse" / "0").string() + " --num-matched 1 --out " +
                   (dir / "poses.txt").string())
                .exit_code,
            0);
  // Nearest camera centre of each orbit view is a neighbour on the orbit.
  for (const auto& [a, b] : ReadPairsFile((dir / "poses.txt").string())) {
    EXPECT_EQ(std::abs(std::stoi(a.substr(0, 3)) - std::stoi(b.substr(0, 3))), 1) << a << " " << b;
  }
}

TEST(SfmCli, VladRetrievalFindsOrbitNeighbours) {
  const fs::path dir = testing::ScratchDir("sfm_retrieval");
  const std::string features = (dir / "features.h5").string(), pairs = (dir / "pairs.txt").string();
  ASSERT_EQ(RunCli("extract --images " + Dataset().mapping_dir + " --max-keypoints 1024 --out " + features).exit_code,
            0);
  const auto r = RunCli("pairs retrieval --features " + features + " --num-matched 1 --clusters 16 --out " + pairs);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto retrieved = ReadPairsFile(pairs);
  ASSERT_EQ(retrieved.size(), static_cast<size_t>(kNumImages));
  // Sequential pairs with loop closure: the window plus the retrieved neighbours, deduplicated.
  const std::string seq = (dir / "seq.txt").string();
  ASSERT_EQ(RunCli("pairs sequential --images " + Dataset().mapping_dir +
                   " --num-matched 1 --loop-closure 2 --features " + features + " --clusters 16 --out " + seq)
                .exit_code,
            0);
  const auto seq_pairs = ReadPairsFile(seq);
  EXPECT_GE(seq_pairs.size(), static_cast<size_t>(kNumImages));  // more than the 5 window pairs
  EXPECT_EQ(CleanPairs(seq_pairs, nullptr).size(), seq_pairs.size());
  // The most similar view of each orbit view is one of its two orbit neighbours.
  size_t neighbours = 0;
  for (const auto& [a, b] : retrieved)
    neighbours += std::abs(std::stoi(a.substr(0, 3)) - std::stoi(b.substr(0, 3))) == 1;
  EXPECT_GE(neighbours, static_cast<size_t>(kNumImages - 1)) << r.output;
}

TEST(SfmCli, TriangulatesAReferenceModelWithFixedPoses) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("sfm_triangulate");
  const std::string features = (dir / "features.h5").string(), matches = (dir / "matches.h5").string();
  const std::string pairs = (dir / "pairs.txt").string();
  ASSERT_EQ(RunCli("extract --images " + Dataset().mapping_dir + " --max-keypoints 1024 --out " + features).exit_code,
            0);
  const auto p = RunCli("pairs poses --model " + Dataset().gt_model_dir + " --num-matched 3 --out " + pairs);
  ASSERT_EQ(p.exit_code, 0) << p.output;
  ASSERT_EQ(RunCli("match --matcher nn --ratio 0.8 --pairs " + pairs + " --features " + features + " --out " + matches)
                .exit_code,
            0);
  const auto r =
      RunCli("triangulate --reference " + Dataset().gt_model_dir + " --images " + Dataset().mapping_dir + " --pairs " +
             pairs + " --features " + features + " --matches " + matches + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Reconstruction model = ReadModel((dir / "out" / "model").string());
  ASSERT_EQ(model.images.size(), static_cast<size_t>(kNumImages));
  for (const auto& [id, image] : model.images) {
    const Rigid3d& gt = Dataset().mapping_poses.at(image.name);
    EXPECT_LT((image.cam_from_world.translation - gt.translation).norm(), 1e-9) << image.name;
    EXPECT_LT(RotationDifferenceDegrees(image.cam_from_world.rotation, gt.rotation), 1e-6) << image.name;
  }
  const ModelStatistics stats = ComputeModelStatistics(model);
  EXPECT_GT(stats.num_points3D, 200u);
  EXPECT_LT(stats.mean_reprojection_error, 1.0);
  // Exact poses give points on the scene's surfaces: inside the ground square and below the wall top
  // (a few percent are T-junctions where a box edge crosses the wall or sky: not surface points).
  const double g = BlocksSceneOptions{}.ground_half_size + 0.05;
  size_t inside = 0;
  for (const auto& [id, point] : model.points3D) {
    inside += std::abs(point.xyz.x()) <= g && std::abs(point.xyz.y()) <= g && point.xyz.z() > -0.05 &&
              point.xyz.z() < BlocksSceneOptions{}.wall_height + 0.05;
  }
  EXPECT_GE(inside, model.points3D.size() * 95 / 100);

  // A COLMAP 3.12+ reference (rigs and frames): triangulated by the installed
  // 3.8 point_triangulator through a 3.8 copy, written back in the 3.12 layout.
  Reconstruction reference = ReadModel(Dataset().gt_model_dir);
  AddTrivialRigsAndFrames(reference);
  WriteModel(reference, (dir / "ref312").string(), ModelFormat::kBinary);
  const auto r312 = RunCli("triangulate --reference " + (dir / "ref312").string() + " --images " +
                           Dataset().mapping_dir + " --pairs " + pairs + " --features " + features + " --matches " +
                           matches + " --out " + (dir / "out312").string());
  ASSERT_EQ(r312.exit_code, 0) << r312.output;
  EXPECT_TRUE(fs::exists(dir / "out312" / "model" / "rigs.bin"));
  const Reconstruction model312 = ReadModel((dir / "out312" / "model").string());
  EXPECT_EQ(model312.frames.size(), reference.frames.size());
  EXPECT_GT(ComputeModelStatistics(model312).num_points3D, 200u);
  // eval model reads either layout.
  const auto e =
      RunCli("eval model --model " + (dir / "out312" / "model").string() + " --gt-model " + Dataset().gt_model_dir);
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("registered " + std::to_string(kNumImages) + "/"), std::string::npos) << e.output;
}

TEST(SfmCli, CameraModesSharePerFolderOrSingle) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("sfm_camera_modes");
  // Two "cameras": the first half of the views in cam_a/, the rest in cam_b/.
  for (size_t i = 0; i < Dataset().mapping_names.size(); ++i) {
    const fs::path to = dir / "images" / (i < kNumImages / 2 ? "cam_a" : "cam_b") / Dataset().mapping_names[i];
    fs::create_directories(to.parent_path());
    fs::copy_file(fs::path(Dataset().mapping_dir) / Dataset().mapping_names[i], to);
  }
  for (const auto& [mode, expected] : std::vector<std::pair<std::string, size_t>>{
           {"per-folder", 2}, {"single", 1}, {"per-image", static_cast<size_t>(kNumImages)}}) {
    const fs::path ws = dir / mode;
    const auto r = RunCli("sfm --images " + (dir / "images").string() + " --out " + ws.string() +
                          " --matcher nn --max-keypoints 512 --camera-mode " + mode);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((ws / "database.db").c_str(), &db), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db, "SELECT COUNT(DISTINCT camera_id) FROM images", -1, &stmt, nullptr);
    ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
    EXPECT_EQ(static_cast<size_t>(sqlite3_column_int(stmt, 0)), expected) << mode;
    sqlite3_finalize(stmt);
    sqlite3_close(db);
  }
}

TEST(SfmCli, BadInputsFailWithOneLineNamingTheCulprit) {
  const fs::path dir = testing::ScratchDir("sfm_bad");
  const std::string pairs = (dir / "pairs.txt").string();
  std::ofstream(pairs) << "000.png 001.png\n000.png missing.png\n";
  auto r = RunCli(SfmArgs(dir / "ws1", "--matcher nn --pairs " + pairs));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("missing.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pairs.txt"), std::string::npos) << r.output;

  r = RunCli("sfm --images " + Dataset().mapping_dir + " --out " + (dir / "ws2").string() +
             " --colmap /nonexistent/colmap");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("/nonexistent/colmap"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "ws2" / "features.h5"));

  const std::string intrinsics = (dir / "intrinsics.txt").string();
  std::ofstream(intrinsics) << "000.png PINHOLE 640 480 500 500 320 240\n001.png PINHOLE 640 480 500 320 240\n";
  r = RunCli("sfm --images " + Dataset().mapping_dir + " --out " + (dir / "ws3").string() +
             " --matcher nn --intrinsics " + intrinsics);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("intrinsics.txt:2"), std::string::npos) << r.output;

  r = RunCli("sfm --images " + Dataset().mapping_dir + " --out " + (dir / "ws4").string() +
             " --sift-contrast-threshold 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--sift-contrast-threshold"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "ws4" / "features.h5"));

  const std::string not_db = (dir / "notes.db").string();
  std::ofstream(not_db) << "these are notes, not a database; long enough to be read as a header by sqlite\n";
  const std::string features = (dir / "f.h5").string();
  ASSERT_EQ(RunCli("extract --images " + Dataset().mapping_dir + " --max-keypoints 64 --out " + features).exit_code, 0);
  r = RunCli("import --database " + not_db + " --features " + features + " --matches " + features);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("not a COLMAP database"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("notes.db"), std::string::npos) << r.output;
  // The run's configuration line ("sceneglue import: --database ..."), then one line: the error.
  const std::string config = "sceneglue import: --database " + not_db;
  ASSERT_EQ(r.output.rfind(config, 0), 0u) << r.output;
  const std::string rest = r.output.substr(r.output.find('\n') + 1);
  EXPECT_EQ(std::count(rest.begin(), rest.end(), '\n'), 1) << rest;
  EXPECT_EQ(rest.rfind("error: ", 0), 0u) << rest;
}

}  // namespace
}  // namespace sceneglue
