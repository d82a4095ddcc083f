// `sceneglue localize` and `eval localization` on a rendered scene: a
// reference model triangulated from the GT cameras, held-out query views
// localized against it, compared with their true poses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "colmap_bridge/colmap_runner.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "localization/localization_eval.h"
#include "localization/query_localizer.h"
#include "pairs/pair_file.h"
#include "scene/intrinsics_list.h"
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

using testing::HaveColmap;

void WriteList(const fs::path& path, const std::vector<std::string>& names) {
  std::ofstream out(path);
  for (const std::string& n : names) out << n << "\n";
}

TEST(LocalizeCli, LocalizesHeldOutViewsWithinAachenThresholds) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("localize");
  SyntheticDatasetOptions options;
  options.num_images = 8;
  options.num_queries = 4;
  options.arc_degrees = 70;
  const SyntheticDataset data = WriteSyntheticDataset(options, (dir / "scene").string());
  const std::string f = (dir / "f.h5").string(), q = (dir / "q.h5").string();
  WriteList(dir / "queries.txt", data.query_names);
  WriteList(dir / "db.txt", data.mapping_names);
  auto run = [&](const std::string& args) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
    return r.output;
  };
  run("extract --images " + data.mapping_dir + " --max-keypoints 1024 --out " + f);
  run("extract --images " + data.root + " --image-list " + (dir / "queries.txt").string() +
      " --max-keypoints 1024 --out " + q);
  run("pairs poses --model " + data.gt_model_dir + " --num-matched 3 --out " + (dir / "tri_pairs.txt").string());
  run("match --matcher nn --ratio 0.8 --pairs " + (dir / "tri_pairs.txt").string() + " --features " + f + " --out " +
      (dir / "tri_matches.h5").string());
  run("triangulate --reference " + data.gt_model_dir + " --images " + data.mapping_dir + " --pairs " +
      (dir / "tri_pairs.txt").string() + " --features " + f + " --matches " + (dir / "tri_matches.h5").string() +
      " --out " + (dir / "ref").string());
  run("pairs exhaustive --image-list " + (dir / "queries.txt").string() + " --ref-list " + (dir / "db.txt").string() +
      " --out " + (dir / "loc_pairs.txt").string());
  run("match --matcher sceneglue --pairs " + (dir / "loc_pairs.txt").string() + " --features " + q +
      " --features-ref " + f + " --out " + (dir / "loc_matches.h5").string());
  const std::string poses = (dir / "poses.txt").string();
  const std::string out = run("localize --reference " + (dir / "ref" / "model").string() + " --queries " + data.root +
                              "/queries_with_intrinsics.txt --pairs " + (dir / "loc_pairs.txt").string() +
                              " --features " + q + " --matches " + (dir / "loc_matches.h5").string() + " --out " +
                              poses + " --names full --covisibility-clustering");
  EXPECT_NE(out.find("localized 4 / 4 queries"), std::string::npos) << out;
  ASSERT_TRUE(fs::exists(poses + "_logs.json"));
  const auto estimated = ReadPosesFile(poses);
  const LocalizationEvaluation e = EvaluateLocalization(estimated, data.query_poses, ParsePoseThresholds("aachen"));
  EXPECT_EQ(e.all.recall[0], 1.0);
  EXPECT_LT(e.all.median_position_error, 0.05);
  EXPECT_LT(e.all.median_rotation_error_deg, 0.5);

  // --refine: the query keypoints move towards the reference observations; the poses stay as good.
  {
    const std::string refined = (dir / "poses_refined.txt").string();
    const std::string args = "localize --reference " + (dir / "ref" / "model").string() + " --queries " + data.root +
                             "/queries_with_intrinsics.txt --pairs " + (dir / "loc_pairs.txt").string() +
                             " --features " + q + " --features-ref " + f + " --matches " +
                             (dir / "loc_matches.h5").string() + " --names full --refine";
    const auto missing = RunCli(args + " --out " + refined);
    EXPECT_NE(missing.exit_code, 0);
    EXPECT_NE(missing.output.find("--refine needs --images"), std::string::npos) << missing.output;
    const std::string log =
        run(args + " --out " + refined + " --images " + data.root + " --images-ref " + data.mapping_dir);
    EXPECT_NE(log.find("[2/4] refining the query keypoints"), std::string::npos) << log;
    EXPECT_NE(log.find("localized 4 / 4 queries"), std::string::npos) << log;
    const LocalizationEvaluation r =
        EvaluateLocalization(ReadPosesFile(refined), data.query_poses, ParsePoseThresholds("aachen"));
    EXPECT_EQ(r.all.recall[0], 1.0);
    EXPECT_LT(r.all.median_position_error, 0.05);
  }

  // Half of each query's retrieval pairs replaced by wrong images (matches
  // scrambled into random keypoints): still >= 90% within (0.25 m, 2 deg).
  {
    const Reconstruction reference = ReadModel((dir / "ref" / "model").string());
    const QueryLocalizer localizer(reference, LocalizerOptions{});
    const FeatureFileReader qf(q), mf(f);
    const H5File matches((dir / "loc_matches.h5").string(), H5Mode::kReadOnly);
    std::mt19937 rng(4);
    std::map<std::string, Rigid3d> robust;
    for (const std::string& query : data.query_names) {
      const ImageFeatures features = qf.Read(query);
      std::vector<RetrievedMatches> retrieved;
      for (size_t k = 0; k < data.mapping_names.size(); ++k) {
        auto m = ReadPairMatches(matches, query, data.mapping_names[k], features.Size(),
                                 mf.Read(data.mapping_names[k]).Size());
        ASSERT_TRUE(m);
        if (k % 2 == 1) {
          const size_t n = reference.FindImageByName(data.mapping_names[k])->points2D.size();
          for (int32_t& j : m->matches0) {
            if (j >= 0) j = static_cast<int32_t>(rng() % n);
          }
        }
        retrieved.push_back({data.mapping_names[k], *m});
      }
      const QueryLocalization r = localizer.Localize(data.camera, features, retrieved);
      if (r.success) robust[query] = r.cam_from_world;
    }
    EXPECT_GE(EvaluateLocalization(robust, data.query_poses, ParsePoseThresholds("aachen")).all.recall[0], 0.9);
  }

  // Bad inputs: one-line errors naming the file.
  {
    const std::string bad_pairs = (dir / "bad_pairs.txt").string();
    std::ofstream(bad_pairs) << "query/999.png 000.png\n";
    const auto r = RunCli("localize --reference " + (dir / "ref" / "model").string() + " --queries " + data.root +
                          "/queries_with_intrinsics.txt --pairs " + bad_pairs + " --features " + q + " --matches " +
                          (dir / "loc_matches.h5").string() + " --out " + (dir / "bad.txt").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("query/999.png"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("bad_pairs.txt"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "bad.txt"));
    std::ofstream(bad_pairs) << data.query_names[0] << " 999.png\n";
    const auto r2 = RunCli("localize --reference " + (dir / "ref" / "model").string() + " --queries " + data.root +
                           "/queries_with_intrinsics.txt --pairs " + bad_pairs + " --features " + q + " --matches " +
                           (dir / "loc_matches.h5").string() + " --out " + (dir / "bad.txt").string());
    EXPECT_NE(r2.exit_code, 0);
    EXPECT_NE(r2.output.find("999.png is not in the reference model"), std::string::npos) << r2.output;
    const std::string bad_list = (dir / "bad_list.txt").string();
    std::ofstream(bad_list) << "# queries\n" << data.query_names[0] << " FISHEYE_PINHOLE 640 480 500 320 240\n";
    const auto r3 = RunCli("localize --reference " + (dir / "ref" / "model").string() + " --queries " + bad_list +
                           " --pairs " + (dir / "loc_pairs.txt").string() + " --features " + q + " --matches " +
                           (dir / "loc_matches.h5").string() + " --out " + (dir / "bad.txt").string());
    EXPECT_NE(r3.exit_code, 0);
    EXPECT_NE(r3.output.find("bad_list.txt:2"), std::string::npos) << r3.output;
    EXPECT_NE(r3.output.find("unknown camera model"), std::string::npos) << r3.output;
  }

  // The evaluator: recall line, and a missing query is listed and counted as a failure.
  const std::string gt = (dir / "gt.txt").string();
  std::vector<std::pair<std::string, Rigid3d>> gt_poses(data.query_poses.begin(), data.query_poses.end());
  WritePosesFile(gt, gt_poses);
  std::vector<std::pair<std::string, Rigid3d>> partial(estimated.begin(), std::prev(estimated.end()));
  WritePosesFile((dir / "partial.txt").string(), partial);
  const std::string report = run("eval localization --poses " + (dir / "partial.txt").string() + " --gt " + gt);
  EXPECT_NE(report.find("0.25m,2deg: 75.0%"), std::string::npos) << report;
  EXPECT_NE(report.find("1 queries missing"), std::string::npos) << report;
  EXPECT_NE(report.find(std::prev(estimated.end())->first), std::string::npos) << report;
}

TEST(LocalizationFormats, QueryListsWithEveryModelAndPosesFilesRoundTrip) {
  const fs::path dir = testing::ScratchDir("loc_formats");
  std::ofstream(dir / "q.txt") << "# all HLoc query-list models\n"
                                  "a.jpg SIMPLE_PINHOLE 800 600 700 400 300\n"
                                  "b.jpg PINHOLE 800 600 700 710 400 300\n"
                                  "c.jpg SIMPLE_RADIAL 800 600 700 400 300 -0.01\n"
                                  "d.jpg RADIAL 800 600 700 400 300 -0.01 0.002\n"
                                  "e.jpg OPENCV 800 600 700 710 400 300 -0.01 0.002 0.0001 -0.0002\n";
  const auto cameras = ReadIntrinsicsList((dir / "q.txt").string());
  ASSERT_EQ(cameras.size(), 5u);
  WriteIntrinsicsList((dir / "q2.txt").string(), cameras);
  const auto again = ReadIntrinsicsList((dir / "q2.txt").string());
  for (const auto& [name, camera] : cameras) EXPECT_TRUE(again.at(name) == camera) << name;
  std::vector<std::pair<std::string, Rigid3d>> poses;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const char* name : {"x.jpg", "night/y.jpg"}) {
    poses.emplace_back(name, Rigid3d(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized(),
                                     Eigen::Vector3d(u(rng), u(rng), u(rng))));
  }
  WritePosesFile((dir / "p.txt").string(), poses);
  const auto read = ReadPosesFile((dir / "p.txt").string());
  for (const auto& [name, pose] : poses) {
    EXPECT_LT(RotationDifferenceDegrees(read.at(name).rotation, pose.rotation), 1e-9);
    EXPECT_LT((read.at(name).translation - pose.translation).norm(), 1e-15);
  }
}

TEST(LocalizationEval, ThresholdsAndBadFiles) {
  EXPECT_EQ(ParsePoseThresholds("aachen").size(), 3u);
  EXPECT_EQ(ParsePoseThresholds("inloc")[2].position_m, 1.0);
  const auto custom = ParsePoseThresholds("0.1,1;2,20");
  ASSERT_EQ(custom.size(), 2u);
  EXPECT_EQ(custom[1].rotation_deg, 20.0);
  EXPECT_THROW(ParsePoseThresholds("0.1;2"), Error);
  const fs::path dir = testing::ScratchDir("poses_bad");
  std::ofstream(dir / "p.txt") << "a.jpg 1 0 0 0 1 2 3\nb.jpg 1 0 0 0 1 2\n";
  try {
    ReadPosesFile((dir / "p.txt").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.txt:2"), std::string::npos) << e.what();
  }
  // Breakdown by prefix.
  const Rigid3d identity;
  Rigid3d off = identity;
  off.translation = Eigen::Vector3d(1, 0, 0);
  const auto e = EvaluateLocalization({{"day/a", identity}, {"night/b", off}},
                                      {{"day/a", identity}, {"night/b", identity}}, ParsePoseThresholds("aachen"));
  ASSERT_EQ(e.by_prefix.size(), 2u);
  EXPECT_EQ(e.by_prefix[0].prefix, "day");
  EXPECT_EQ(e.by_prefix[0].recall[0], 1.0);
  EXPECT_EQ(e.by_prefix[1].recall[0], 0.0);
  EXPECT_EQ(e.by_prefix[1].recall[2], 1.0);
  EXPECT_EQ(e.all.recall[0], 0.5);
}

}  // namespace
}  // namespace sceneglue
