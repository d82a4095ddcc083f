// The pipeline steps called in-process (no CLI): extract -> pairs -> match ->
// import -> verify on a rendered scene, each step's summary and its resume;
// then the demo (sfm + localize) when COLMAP is installed.
#include <gtest/gtest.h>

#include <filesystem>

#include "colmap_bridge/database.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "storage/h5_file.h"
#include "pipelines/demo.h"
#include "pipelines/extract.h"
#include "pipelines/import.h"
#include "pipelines/match.h"
#include "pipelines/pairs.h"
#include "pipelines/verify.h"
#include "synthetic/synthetic_dataset.h"
#include "tests/colmap_available.h"
#include "tests/test_paths.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

TEST(PipelineSteps, ExtractPairsMatchImportVerifyInProcessAndResume) {
  const fs::path dir = testing::ScratchDir("pipeline_steps");
  SyntheticDatasetOptions data_options;
  data_options.num_images = 5;
  const SyntheticDataset data = WriteSyntheticDataset(data_options, (dir / "scene").string());
  const size_t n = data.mapping_names.size();

  ExtractOptions extract;
  extract.images = data.mapping_dir;
  extract.max_keypoints = 1024;
  extract.out = (dir / "features.h5").string();
  const ExtractSummary extracted = RunExtract(extract);
  EXPECT_EQ(extracted.images_in_output, n);
  EXPECT_EQ(extracted.images_extracted, n);
  EXPECT_EQ(RunExtract(extract).images_extracted, 0u) << "a rerun extracts nothing";

  PairsOptions pairs;
  pairs.method = "exhaustive";
  pairs.images = data.mapping_dir;
  pairs.out = (dir / "pairs.txt").string();
  EXPECT_EQ(RunPairs(pairs).size(), n * (n - 1) / 2);

  MatchOptions match;
  match.pairs = pairs.out;
  match.features = extract.out;
  match.matcher = "nn";
  match.ratio = 0.8;
  match.out = (dir / "matches.h5").string();
  const MatchSummary matched = RunMatch(match);
  EXPECT_EQ(matched.pairs_in_output, n * (n - 1) / 2);
  EXPECT_EQ(matched.pairs_matched, n * (n - 1) / 2);
  EXPECT_GT(matched.matches, 20 * matched.pairs_matched) << "the rendered views overlap";
  const MatchSummary rematched = RunMatch(match);
  EXPECT_EQ(rematched.pairs_matched, 0u);
  EXPECT_EQ(rematched.pairs_in_output, matched.pairs_in_output);

  ImportStepOptions import;
  import.database = (dir / "database.db").string();
  import.colmap_version = "3.8";  // a new database in 3.8's layout, no colmap binary needed
  import.features = extract.out;
  import.matches = match.out;
  import.pairs = pairs.out;
  const ImportSummary imported = RunImport(import);
  EXPECT_EQ(imported.images_added, n);
  EXPECT_EQ(imported.pairs_written, n * (n - 1) / 2);
  EXPECT_EQ(imported.matches_written, matched.matches);

  VerifyOptions verify;
  verify.database = import.database;
  verify.pairs_file = pairs.out;
  verify.method = "ours";
  const VerifySummary verified = RunVerify(verify, nullptr);
  EXPECT_EQ(verified.pairs, n * (n - 1) / 2);
  EXPECT_GE(verified.verified, n - 1) << "at least the neighbouring views verify";
  EXPECT_GT(verified.inliers, 0u);
  EXPECT_EQ(ColmapDatabase(import.database).ReadTwoViewGeometryPairIds().size(), verified.pairs);

  verify.method = "colmap";
  EXPECT_THROW(RunVerify(verify, nullptr), Error) << "colmap verification without a colmap runner";
}

// --parallel-pairs: the same matches as one pair at a time (SceneGlue at the
// same per-pair thread count, so the same arithmetic; nn exactly), in the same file layout.
TEST(PipelineSteps, PairsMatchedInParallelEqualOnePairAtATime) {
  const fs::path dir = testing::ScratchDir("pipeline_parallel_pairs");
  SyntheticDatasetOptions data_options;
  data_options.num_images = 4;
  const SyntheticDataset data = WriteSyntheticDataset(data_options, (dir / "scene").string());
  ExtractOptions extract;
  extract.images = data.mapping_dir;
  extract.max_keypoints = 512;
  extract.out = (dir / "features.h5").string();
  RunExtract(extract);
  PairsOptions pairs;
  pairs.method = "exhaustive";
  pairs.images = data.mapping_dir;
  pairs.out = (dir / "pairs.txt").string();
  const std::vector<ImagePair> pair_list = RunPairs(pairs);
  const FeatureFileReader features(extract.out);

  for (const std::string matcher : {"nn", "sceneglue"}) {
    MatchOptions one;
    one.pairs = pairs.out;
    one.features = extract.out;
    one.matcher = matcher;
    one.ratio = 0.8;
    one.threads = 1;
    one.out = (dir / ("one_" + matcher + ".h5")).string();
    MatchOptions parallel = one;
    parallel.threads = 2;  // shared by 2 pairs: 1 thread each, as `one`
    parallel.parallel_pairs = 2;
    parallel.out = (dir / ("parallel_" + matcher + ".h5")).string();
    EXPECT_EQ(RunMatch(one).pairs_matched, pair_list.size());
    EXPECT_EQ(RunMatch(parallel).pairs_matched, pair_list.size());
    const H5File one_file(one.out, H5Mode::kReadOnly), parallel_file(parallel.out, H5Mode::kReadOnly);
    for (const auto& [a, b] : pair_list) {
      const size_t n0 = features.Read(a).Size(), n1 = features.Read(b).Size();
      const auto expected = ReadPairMatches(one_file, a, b, n0, n1);
      const auto got = ReadPairMatches(parallel_file, a, b, n0, n1);
      ASSERT_TRUE(expected && got) << matcher << " " << a << " " << b;
      EXPECT_EQ(got->matches0, expected->matches0) << matcher << " " << a << " " << b;
      EXPECT_GT(expected->NumMatches(), 20u) << "the rendered views overlap";
    }
  }
  MatchOptions bad;
  bad.pairs = pairs.out;
  bad.features = extract.out;
  bad.out = (dir / "bad.h5").string();
  bad.parallel_pairs = 0;
  EXPECT_THROW(RunMatch(bad), Error);
  bad.parallel_pairs = kMaxParallelPairs + 1;
  EXPECT_THROW(RunMatch(bad), Error);
}

TEST(PipelineSteps, DemoReconstructsAndLocalizesInProcess) {
  if (!testing::HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  DemoOptions demo;
  demo.out = testing::ScratchDir("pipeline_demo").string();
  demo.num_images = 8;
  demo.num_queries = 2;
  demo.matcher = "nn";
  demo.max_keypoints = 1024;
  const DemoSummary summary = RunDemo(demo);
  EXPECT_EQ(summary.registered_images, 8u);
  EXPECT_GT(summary.points3D, 100u);
  ASSERT_EQ(summary.query_recall_aachen.size(), 3u);
  EXPECT_EQ(summary.query_recall_aachen.back(), 1.0) << "both held-out views localized within 5 m, 10 deg";
  EXPECT_TRUE(fs::exists(fs::path(demo.out) / "sfm" / "query_poses.txt")) << "the localize step wrote its poses";
}

}  // namespace
}  // namespace sceneglue
