// `sceneglue colmap-match` on a database filled by `colmap feature_extractor`,
// then `colmap mapper`; resumption after a kill; `sceneglue batch`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "scene/model_io.h"
#include "synthetic/synthetic_dataset.h"
#include "tests/cli_runner.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

constexpr int kNumImages = 6;
constexpr size_t kNumPairs = kNumImages * (kNumImages - 1) / 2;

std::unique_ptr<ColmapRunner> Colmap() {
  try {
    return std::make_unique<ColmapRunner>(ColmapRunnerOptions{});
  } catch (const Error&) {
    return nullptr;
  }
}

const SyntheticDataset& Dataset() {
  static const SyntheticDataset dataset = [] {
    SyntheticDatasetOptions options;
    options.num_images = kNumImages;
    options.arc_degrees = 60;
    return WriteSyntheticDataset(options, (testing::ScratchDir("colmap_match_scene") / "scene").string());
  }();
  return dataset;
}

// A database as a COLMAP user has it after feature extraction.
std::string ExtractWithColmap(const ColmapRunner& colmap, const fs::path& dir) {
  const std::string db = (dir / "database.db").string();
  const auto& p = Dataset().camera.params;
  colmap.Run("feature_extractor",
             {{"database_path", db},
              {"image_path", Dataset().mapping_dir},
              {"ImageReader.single_camera", "1"},
              {"ImageReader.camera_model", "PINHOLE"},
              {"ImageReader.camera_params", std::to_string(p[0]) + "," + std::to_string(p[1]) + "," +
                                                std::to_string(p[2]) + "," + std::to_string(p[3])},
              {"SiftExtraction.use_gpu", "0"},
              {"SiftExtraction.max_num_features", "2048"}});
  return db;
}

std::vector<std::vector<float>> AllKeypoints(const std::string& db) {
  ColmapDatabase database(db);
  std::vector<std::vector<float>> all;
  for (const DatabaseImage& image : database.ReadImages()) all.push_back(database.ReadKeypoints(image.image_id)->data);
  return all;
}

TEST(ColmapMatchCli, DropInMatchingThenColmapMapperRegistersEveryImage) {
  const auto colmap = Colmap();
  if (!colmap) GTEST_SKIP() << "colmap binary not in PATH";
  for (const std::string matcher : {"nn", "sceneglue"}) {
    SCOPED_TRACE(matcher);
    const fs::path dir = testing::ScratchDir("colmap_match_" + matcher);
    const std::string db = ExtractWithColmap(*colmap, dir);
    const auto keypoints_before = AllKeypoints(db);
    const auto r = RunCli("colmap-match --database_path " + db + " --exhaustive --matcher " + matcher);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    {
      ColmapDatabase database(db);
      EXPECT_EQ(database.NumRows("matches"), kNumPairs);
      EXPECT_EQ(database.NumRows("two_view_geometries"), kNumPairs);
    }
    EXPECT_EQ(AllKeypoints(db), keypoints_before);  // keypoints are never rewritten
    fs::create_directories(dir / "sparse");
    colmap->Map(db, Dataset().mapping_dir, (dir / "sparse").string(),
                {{"Mapper.ba_refine_focal_length", "0"}, {"Mapper.ba_refine_extra_params", "0"}});
    EXPECT_EQ(ReadModel((dir / "sparse" / "0").string()).images.size(), static_cast<size_t>(kNumImages));
  }
}

// Every pair's matches, by image names, as the database stores them.
std::map<std::string, std::vector<FeatureMatch>> AllMatches(const std::string& db) {
  ColmapDatabase database(db);
  const std::vector<DatabaseImage> images = database.ReadImages();
  std::map<std::string, std::vector<FeatureMatch>> all;
  for (size_t i = 0; i < images.size(); ++i) {
    for (size_t j = i + 1; j < images.size(); ++j) {
      const auto matches = database.ReadMatches(images[i].image_id, images[j].image_id);
      if (matches) all[images[i].name + " " + images[j].name] = *matches;
    }
  }
  return all;
}

// --parallel-pairs 2 (one thread per pair) writes, pair by pair, the matches
// that one pair at a time on one thread writes.
TEST(ColmapMatchCli, PairsMatchedInParallelEqualOnePairAtATime) {
  const auto colmap = Colmap();
  if (!colmap) GTEST_SKIP() << "colmap binary not in PATH";
  std::string last_database;
  for (const std::string matcher : {"nn", "sceneglue"}) {
    SCOPED_TRACE(matcher);
    const fs::path dir = testing::ScratchDir("colmap_match_parallel_" + matcher);
    const std::string one = ExtractWithColmap(*colmap, dir);
    last_database = one;
    const std::string parallel = (dir / "parallel.db").string();
    fs::copy_file(one, parallel);
    const std::string args = " --exhaustive --matcher " + matcher + " --batch_size 4";
    const auto r1 = RunCli("colmap-match --database_path " + one + args + " --threads 1 --parallel-pairs 1");
    ASSERT_EQ(r1.exit_code, 0) << r1.output;
    const auto r2 = RunCli("colmap-match --database_path " + parallel + args + " --threads 2 --parallel-pairs 2");
    ASSERT_EQ(r2.exit_code, 0) << r2.output;
    const auto expected = AllMatches(one), got = AllMatches(parallel);
    ASSERT_EQ(expected.size(), kNumPairs);
    EXPECT_EQ(got, expected);
    for (const auto& [pair, matches] : expected) EXPECT_GT(matches.size(), 20u) << pair << ": the views overlap";
  }
  const auto bad = RunCli("colmap-match --database_path " + last_database + " --exhaustive --parallel-pairs 0");
  EXPECT_NE(bad.exit_code, 0) << bad.output;
}

TEST(ColmapMatchCli, KilledRunLeavesAValidDatabaseAndResumes) {
  const auto colmap = Colmap();
  if (!colmap) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("colmap_match_kill");
  const std::string db = ExtractWithColmap(*colmap, dir);
  const std::string args = "colmap-match --database_path " + db + " --exhaustive --matcher nn --batch_size 4";
  const auto killed = RunCli(args, "SCENEGLUE_TEST_ABORT_AFTER=5");
  ASSERT_NE(killed.exit_code, 0) << killed.output;
  {
    ColmapDatabase database(db);  // opens: whole batches only
    EXPECT_EQ(database.NumRows("matches"), 8u);
  }
  const auto resumed = RunCli(args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("matching 7 of 15 pairs"), std::string::npos) << resumed.output;
  ColmapDatabase database(db);
  EXPECT_EQ(database.NumRows("matches"), kNumPairs);
  EXPECT_EQ(database.NumRows("two_view_geometries"), kNumPairs);
}

TEST(BatchCli, ContinuesPastAFailingSceneAndWritesOneTable) {
  if (!Colmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("batch");
  fs::create_directories(dir / "empty_scene");
  std::ofstream(dir / "scenes.txt") << "# two scenes\n" << Dataset().mapping_dir << " ws_good\nempty_scene ws_bad\n";
  const auto r = RunCli("batch --scenes " + (dir / "scenes.txt").string() + " --matcher nn --camera-mode single");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 of 2 scenes failed"), std::string::npos) << r.output;
  std::ifstream csv(dir / "batch_summary.csv");
  ASSERT_TRUE(csv);
  std::string header, good, bad;
  std::getline(csv, header);
  std::getline(csv, good);
  std::getline(csv, bad);
  EXPECT_NE(good.find(",ok,6,6,"), std::string::npos) << good;
  EXPECT_NE(bad.find(",failed,"), std::string::npos) << bad;
  EXPECT_NE(bad.find("no images"), std::string::npos) << bad;
  EXPECT_TRUE(fs::exists(dir / "batch_summary.md"));
  EXPECT_TRUE(fs::exists(dir / "ws_good" / "sparse" / "0"));
}

}  // namespace
}  // namespace sceneglue
