// extract -> match -> eval -> viz through the executable, on a synthetic
// homography dataset: precision, resumption after a kill, and bad inputs.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "cli_runner.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "storage/h5_file.h"
#include "synthetic/random_homography.h"
#include "synthetic/textured_scene.h"
#include "test_paths.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

using testing::RunCli;

// An HPatches-layout folder: 1.png and k.png = 1.png warped by H_1_k.
fs::path MakeSyntheticDataset(const std::string& name, int num_views) {
  const fs::path dir = testing::ScratchDir(name) / "dataset";
  fs::create_directories(dir);
  const cv::Mat image0 = RenderTexturedScene(TexturedSceneOptions{}, 31);
  cv::imwrite((dir / "1.png").string(), image0);
  std::mt19937_64 rng(31);
  HomographySamplerOptions sampler;
  sampler.max_rotation_deg = 15;
  for (int k = 2; k <= num_views; ++k) {
    const cv::Matx33d h = SampleHomography(sampler, 640, 480, rng);
    cv::imwrite((dir / (std::to_string(k) + ".png")).string(), WarpImage(image0, h, 640, 480));
    std::ofstream file(dir / ("H_1_" + std::to_string(k)));
    file.precision(17);
    for (int r = 0; r < 3; ++r) file << h(r, 0) << " " << h(r, 1) << " " << h(r, 2) << "\n";
  }
  return dir;
}

// All pairs of the views, as a pair file.
fs::path WriteAllPairs(const fs::path& dir, int num_views, const fs::path& path) {
  std::ofstream out(path);
  for (int a = 1; a <= num_views; ++a)
    for (int b = a + 1; b <= num_views; ++b) out << a << ".png " << b << ".png\n";
  return path;
}

std::vector<int32_t> Matches(const fs::path& file, const std::string& a, const std::string& b, size_t n0, size_t n1) {
  const H5File h5(file.string(), H5Mode::kReadOnly);
  return ReadPairMatches(h5, a, b, n0, n1).value().matches0;
}

TEST(CliPipeline, NearestNeighborOnASyntheticDatasetIsPrecise) {
  const fs::path dir = MakeSyntheticDataset("pipeline_nn", 3);
  const fs::path work = dir.parent_path();
  auto r =
      RunCli("eval homography-dataset --dataset " + dir.string() + " --write-pairs " + (work / "pairs.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunCli("extract --images " + dir.string() + " --max-keypoints 1024 --out " + (work / "f.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 images extracted"), std::string::npos) << r.output;
  r = RunCli("match --pairs " + (work / "pairs.txt").string() + " --features " + (work / "f.h5").string() +
             " --matcher nn --out " + (work / "m.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunCli("eval homography-dataset --dataset " + dir.string() + " --features " + (work / "f.h5").string() +
             " --matches " + (work / "m.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // "mean: X matches, precision P; ..." -- nn mutual must be >= 0.9 precise at 3 px here.
  const size_t at = r.output.find("precision ", r.output.find("mean:"));
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_GE(std::stod(r.output.substr(at + 10)), 0.9) << r.output;
  EXPECT_NE(r.output.find("2/2 pairs with mean corner error"), std::string::npos) << r.output;
  // The learned matcher says which weights ran: the shipped file and the digest its manifest records.
  r = RunCli("match --pairs " + (work / "pairs.txt").string() + " --features " + (work / "f.h5").string() + " --out " +
             (work / "m_sceneglue.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sceneglue_sift_round15.safetensors (sha256 c6a086635294e02d), engine fast"),
            std::string::npos)
      << r.output;

  // Re-running extract with the same options skips everything already in the
  // file (other options are refused: RobustnessCli.ResumingWithOtherOptionsIsRefusedNamingBoth).
  r = RunCli("extract --images " + dir.string() + " --max-keypoints 1024 --out " + (work / "f.h5").string());
  EXPECT_NE(r.output.find("from 0 images (3 already in"), std::string::npos) << r.output;

  r = RunCli("viz matches --images " + dir.string() + " --features " + (work / "f.h5").string() + " --matches " +
             (work / "m.h5").string() + " --pair \"1.png 2.png\" --out " + (work / "viz.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat viz = cv::imread((work / "viz.png").string());
  EXPECT_EQ(viz.cols, 1280);
  EXPECT_EQ(viz.rows, 480);
}

TEST(CliPipeline, EvalHomographyReportsPrecisionRecallAndAuc) {
  const fs::path dir = MakeSyntheticDataset("pipeline_eval_homography", 2);
  const fs::path report = dir.parent_path() / "report.json";
  const auto r =
      RunCli("eval homography --images " + dir.string() + " --num-pairs 3 --matcher nn --out " + report.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("nn: precision "), std::string::npos) << r.output;
  std::ifstream in(report);
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"precision\"", "\"recall\"", "\"f1\"", "\"auc_at_10px\"", "\"matches_per_pair\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
}

TEST(CliPipeline, MatchResumesAfterAKillWithNothingMissingOrDuplicated) {
  const int views = 5;  // 10 pairs
  const fs::path dir = MakeSyntheticDataset("pipeline_resume", views);
  const fs::path work = dir.parent_path();
  const fs::path pairs = WriteAllPairs(dir, views, work / "pairs.txt");
  ASSERT_EQ(
      RunCli("extract --images " + dir.string() + " --max-keypoints 512 --out " + (work / "f.h5").string()).exit_code,
      0);
  const std::string match = "match --pairs " + pairs.string() + " --features " + (work / "f.h5").string() +
                            " --matcher nn --ratio 0.9 --shard-size 3 --out ";
  ASSERT_EQ(RunCli(match + (work / "clean.h5").string()).exit_code, 0);

  // Killed (abort) after 7 pairs: two shards of 3 were committed, one pair is lost.
  auto r = RunCli(match + (work / "resumed.h5").string(), "SCENEGLUE_TEST_ABORT_AFTER=7");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(work / "resumed.h5"));  // the output only appears whole
  EXPECT_TRUE(fs::exists(work / "resumed.h5.parts"));
  r = RunCli(match + (work / "resumed.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("matching 4 pairs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(6 already in"), std::string::npos) << r.output;

  const H5File clean((work / "clean.h5").string(), H5Mode::kReadOnly);
  const H5File resumed((work / "resumed.h5").string(), H5Mode::kReadOnly);
  auto keys = resumed.GroupsContaining(kMatchMarker);
  EXPECT_EQ(keys.size(), 10u);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::unique(keys.begin(), keys.end()), keys.end());
  const FeatureFileReader features((work / "f.h5").string());
  for (int a = 1; a <= views; ++a) {
    for (int b = a + 1; b <= views; ++b) {
      const std::string n0 = std::to_string(a) + ".png", n1 = std::to_string(b) + ".png";
      const size_t n = features.Read(n0).Size(), m = features.Read(n1).Size();
      EXPECT_EQ(Matches(work / "resumed.h5", n0, n1, n, m), Matches(work / "clean.h5", n0, n1, n, m))
          << n0 << " " << n1;
    }
  }
  // A second kill after the merge changes nothing: the next run has nothing to do.
  r = RunCli(match + (work / "resumed.h5").string());
  EXPECT_NE(r.output.find("matching 0 pairs"), std::string::npos) << r.output;
}

TEST(CliPipeline, QueryAndReferenceFeaturesCanLiveInSeparateFiles) {
  const fs::path dir = MakeSyntheticDataset("pipeline_features_ref", 3);
  const fs::path work = dir.parent_path();
  std::ofstream(work / "queries.txt") << "1.png\n";
  std::ofstream(work / "db.txt") << "2.png\n3.png\n";
  ASSERT_EQ(RunCli("extract --images " + dir.string() + " --image-list " + (work / "queries.txt").string() +
                   " --max-keypoints 512 --out " + (work / "q.h5").string())
                .exit_code,
            0);
  ASSERT_EQ(RunCli("extract --images " + dir.string() + " --image-list " + (work / "db.txt").string() +
                   " --max-keypoints 512 --out " + (work / "db.h5").string())
                .exit_code,
            0);
  EXPECT_EQ(FeatureFileReader((work / "q.h5").string()).ImageNames(), std::vector<std::string>{"1.png"});
  std::ofstream(work / "pairs.txt") << "1.png 2.png\n1.png 3.png\n";
  auto r =
      RunCli("match --matcher nn --pairs " + (work / "pairs.txt").string() + " --features " + (work / "q.h5").string() +
             " --features-ref " + (work / "db.h5").string() + " --out " + (work / "m.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t n = FeatureFileReader((work / "q.h5").string()).Read("1.png").Size();
  const auto m =
      Matches(work / "m.h5", "1.png", "3.png", n, FeatureFileReader((work / "db.h5").string()).Read("3.png").Size());
  EXPECT_GT(std::count_if(m.begin(), m.end(), [](int32_t j) { return j >= 0; }), 50);
  // Without the reference file the database names are missing from the query file.
  r = RunCli("match --matcher nn --pairs " + (work / "pairs.txt").string() + " --features " + (work / "q.h5").string() +
             " --out " + (work / "m2.h5").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("2 image names of the pairs are missing"), std::string::npos) << r.output;
}

TEST(CliPipeline, ExtractResumesAfterAKill) {
  const fs::path dir = MakeSyntheticDataset("pipeline_extract_resume", 4);
  const fs::path out = dir.parent_path() / "f.h5";
  const std::string extract =
      "extract --images " + dir.string() + " --max-keypoints 256 --shard-size 1 --out " + out.string();
  EXPECT_NE(RunCli(extract, "SCENEGLUE_TEST_ABORT_AFTER=2").exit_code, 0);
  const auto r = RunCli(extract);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("from 2 images (2 already in"), std::string::npos) << r.output;
  EXPECT_EQ(FeatureFileReader(out.string()).ImageNames().size(), 4u);
}

TEST(CliPipeline, BadInputsGiveTheirErrorsAndWriteNothingCorrupt) {
  const fs::path dir = MakeSyntheticDataset("pipeline_bad", 2);
  const fs::path work = dir.parent_path();
  ASSERT_EQ(
      RunCli("extract --images " + dir.string() + " --max-keypoints 256 --out " + (work / "f.h5").string()).exit_code,
      0);

  // A truncated JPEG and an empty file among the images.
  const fs::path broken = work / "broken";
  fs::create_directories(broken);
  const std::vector<uchar> jpeg = [&] {
    std::vector<uchar> bytes;
    cv::imencode(".jpg", cv::imread((dir / "1.png").string()), bytes);
    return bytes;
  }();
  std::ofstream(broken / "a_truncated.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), 200);
  std::ofstream(broken / "b_empty.png");
  auto r = RunCli("extract --images " + broken.string() + " --out " + (work / "broken.h5").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("a_truncated.jpg"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work / "broken.h5"));

  // A pair line with one name.
  std::ofstream(work / "one_name.txt") << "1.png 2.png\n2.png\n";
  r = RunCli("match --matcher nn --pairs " + (work / "one_name.txt").string() + " --features " +
             (work / "f.h5").string() + " --out " + (work / "m.h5").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("one_name.txt:2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work / "m.h5"));

  // Names absent from the features: one error with the count and the first names.
  std::ofstream(work / "missing.txt") << "1.png 2.png\n1.png ghost1.png\n2.png ghost2.png\n";
  r = RunCli("match --matcher nn --pairs " + (work / "missing.txt").string() + " --features " +
             (work / "f.h5").string() + " --out " + (work / "m.h5").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("2 image names of the pairs are missing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ghost1.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work / "m.h5"));

  // Self pairs are skipped with a warning and counted.
  std::ofstream(work / "self.txt") << "1.png 1.png\n1.png 2.png\n2.png 1.png\n";
  r = RunCli("match --matcher nn --pairs " + (work / "self.txt").string() + " --features " + (work / "f.h5").string() +
             " --out " + (work / "m.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped 1 self pairs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("removed 1 duplicate pairs"), std::string::npos) << r.output;
}

TEST(CliPipeline, SuperPointNeedsWeightsAndRunsWithTheFixtureWeights) {
  const fs::path dir = MakeSyntheticDataset("pipeline_superpoint", 2);
  auto r = RunCli("extract --conf superpoint_ms --images " + dir.string() + " --out " +
                  (dir.parent_path() / "sp.h5").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no weights given"), std::string::npos) << r.output;
  const auto weights = testing::FixturesDir() / "superpoint_ms_weights.safetensors";
  if (!fs::exists(weights)) GTEST_SKIP() << "fixtures not found: " << weights;
  r = RunCli("extract --conf superpoint_ms --weights " + weights.string() + " --max-keypoints 300 --images " +
             dir.string() + " --out " + (dir.parent_path() / "sp.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ImageFeatures f = FeatureFileReader((dir.parent_path() / "sp.h5").string()).Read("2.png");
  EXPECT_EQ(f.descriptor_dim, 256);
  EXPECT_GT(f.Size(), 0u);
  EXPECT_LE(f.Size(), 300u);
}

TEST(CliPipeline, SceneGlueMatcherRunsTheFullPathWithFixtureWeights) {
  // Mechanics only: the fixture weights are random and 64-d, so the features
  // are random 64-d descriptors at real keypoint positions.
  const auto weights = testing::FixturesDir() / "small_weights.safetensors";
  if (!fs::exists(weights)) GTEST_SKIP() << "fixtures not found: " << weights;
  const fs::path work = testing::ScratchDir("pipeline_sceneglue");
  std::mt19937_64 rng(5);
  std::normal_distribution<float> normal;
  {
    H5File file((work / "f.h5").string(), H5Mode::kCreate);
    for (const char* name : {"a.png", "b.png"}) {
      ImageFeatures f;
      f.descriptor_dim = 64;
      f.width = 640;
      f.height = 480;
      for (int i = 0; i < 80; ++i) {
        f.keypoints.push_back(static_cast<float>(i * 7 % 640));
        f.keypoints.push_back(static_cast<float>(i * 5 % 480));
        f.scores.push_back(0.5f);
        float norm = 0;
        for (int d = 0; d < 64; ++d) norm += std::pow(f.descriptors.emplace_back(normal(rng)), 2.f);
        for (int d = 0; d < 64; ++d) f.descriptors[i * 64 + d] /= std::sqrt(norm);
      }
      WriteImageFeatures(file, name, f, {});
    }
  }
  std::ofstream(work / "pairs.txt") << "a.png b.png\n";
  const auto r =
      RunCli("match --matcher sceneglue --weights " + weights.string() + " --pairs " + (work / "pairs.txt").string() +
             " --features " + (work / "f.h5").string() + " --out " + (work / "m.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const H5File matches((work / "m.h5").string(), H5Mode::kReadOnly);
  const auto m = ReadPairMatches(matches, "a.png", "b.png", 80, 80);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->visibility0.size(), 80u);
  EXPECT_EQ(m->visibility1.size(), 80u);
  for (float v : m->visibility0) {
    EXPECT_GE(v, 0.f);
    EXPECT_LE(v, 1.f);
  }
}

}  // namespace
}  // namespace sceneglue
