// The pipeline steps called in-process (no CLI): extract -> pairs -> match ->
// import -> verify on a rendered scene, each step's summary and its resume;
// then the demo (sfm + localize) when COLMAP is installed.
#include <gtest/gtest.h>

#include <filesystem>

#include "colmap_bridge/database.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "pipelines/demo.h"
#include "pipelines/extract.h"
#include "pipelines/import.h"
#include "pipelines/match.h"
#include "pipelines/pairs.h"
#include "pipelines/refine.h"
#include "pipelines/verify.h"
#include "scene/pixel_convention.h"
#include "storage/h5_file.h"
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
  pairs.method = PairMethod::kExhaustive;
  pairs.images = data.mapping_dir;
  pairs.out = (dir / "pairs.txt").string();
  EXPECT_EQ(RunPairs(pairs).size(), n * (n - 1) / 2);

  MatchOptions match;
  match.pairs = pairs.out;
  match.features = extract.out;
  match.matcher = MatcherKind::kNearestNeighbor;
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
  verify.method = VerificationMethod::kOurs;
  const VerifySummary verified = RunVerify(verify, nullptr);
  EXPECT_EQ(verified.pairs, n * (n - 1) / 2);
  EXPECT_GE(verified.verified, n - 1) << "at least the neighbouring views verify";
  EXPECT_GT(verified.inliers, 0u);
  EXPECT_EQ(ColmapDatabase(import.database).ReadTwoViewGeometryPairIds().size(), verified.pairs);

  verify.method = VerificationMethod::kColmap;
  EXPECT_THROW(RunVerify(verify, nullptr), Error) << "colmap verification without a colmap runner";
}

// Median symmetric epipolar distance (pixels) of a pair's matches under the
// true cameras of the rendered dataset.
double MedianEpipolarErrorPx(const SyntheticDataset& data, const ImageFeatures& f0, const ImageFeatures& f1,
                             const PairMatches& m, const std::string& name0, const std::string& name1) {
  const Rigid3d cam1_from_cam0 = data.mapping_poses.at(name1) * data.mapping_poses.at(name0).Inverse();
  const Eigen::Matrix3d e = CrossProductMatrix(cam1_from_cam0.translation) * cam1_from_cam0.rotation.toRotationMatrix();
  const double f = data.camera.params[0], cx = data.camera.params[2], cy = data.camera.params[3];
  std::vector<double> d;
  for (size_t k = 0; k < m.matches0.size(); ++k) {
    if (m.matches0[k] < 0) continue;
    const Eigen::Vector2d p0 = ToColmapPixel({f0.keypoints[2 * k], f0.keypoints[2 * k + 1]});
    const size_t j = static_cast<size_t>(m.matches0[k]);
    const Eigen::Vector2d p1 = ToColmapPixel({f1.keypoints[2 * j], f1.keypoints[2 * j + 1]});
    const Eigen::Vector3d x0((p0.x() - cx) / f, (p0.y() - cy) / f, 1), x1((p1.x() - cx) / f, (p1.y() - cy) / f, 1);
    const Eigen::Vector3d l1 = e * x0, l0 = e.transpose() * x1;
    const double r = std::abs(x1.dot(l1));
    d.push_back(f * 0.5 * (r / l1.head<2>().norm() + r / l0.head<2>().norm()));
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d.empty() ? 0.0 : d[d.size() / 2];
}

// `refine`: a features file with the same images, counts and descriptors,
// keypoints moved within the bound, and the matches' epipolar error under
// the true cameras down.
TEST(PipelineSteps, RefineMovesMatchedKeypointsTowardsTheTrueGeometry) {
  const fs::path dir = testing::ScratchDir("pipeline_refine");
  SyntheticDatasetOptions data_options;
  data_options.num_images = 4;
  data_options.arc_degrees = 30;
  const SyntheticDataset data = WriteSyntheticDataset(data_options, (dir / "scene").string());
  ExtractOptions extract;
  extract.images = data.mapping_dir;
  extract.max_keypoints = 1024;
  extract.out = (dir / "features.h5").string();
  RunExtract(extract);
  PairsOptions pairs;
  pairs.method = PairMethod::kExhaustive;
  pairs.images = data.mapping_dir;
  pairs.out = (dir / "pairs.txt").string();
  RunPairs(pairs);
  MatchOptions match;
  match.pairs = pairs.out;
  match.features = extract.out;
  match.matcher = MatcherKind::kNearestNeighbor;
  match.ratio = 0.8;
  match.out = (dir / "matches.h5").string();
  RunMatch(match);
  RefineOptions refine;
  refine.features = extract.out;
  refine.matches = match.out;
  refine.pairs = pairs.out;
  refine.images = data.mapping_dir;
  refine.out = (dir / "features_refined.h5").string();
  const RefineSummary summary = RunRefine(refine);
  EXPECT_EQ(summary.num_images, data.mapping_names.size());
  EXPECT_GT(summary.tracks.num_tracks, 100u);
  EXPECT_GT(summary.refinement.num_moved, 100u);

  const FeatureFileReader before(extract.out), after(refine.out);
  ASSERT_EQ(after.ImageNames().size(), before.ImageNames().size());
  const H5File matches(match.out, H5Mode::kReadOnly);
  double error_before = 0, error_after = 0;
  for (const auto& [name0, name1] : ReadPairsFile(pairs.out)) {
    const ImageFeatures a0 = before.Read(name0), a1 = before.Read(name1);
    const ImageFeatures b0 = after.Read(name0), b1 = after.Read(name1);
    ASSERT_EQ(b0.Size(), a0.Size());
    EXPECT_EQ(b0.descriptors, a0.descriptors);
    EXPECT_EQ(b0.scores, a0.scores);
    for (size_t k = 0; k < 2 * a0.Size(); ++k) {
      EXPECT_LE(std::abs(b0.keypoints[k] - a0.keypoints[k]), refine.refinement.max_shift_px + 1e-4);
    }
    const auto m = ReadPairMatches(matches, name0, name1, a0.Size(), a1.Size());
    ASSERT_TRUE(m.has_value());
    error_before += MedianEpipolarErrorPx(data, a0, a1, *m, name0, name1);
    error_after += MedianEpipolarErrorPx(data, b0, b1, *m, name0, name1);
  }
  EXPECT_LT(error_after, error_before);
  refine.out = extract.out;
  EXPECT_THROW(RunRefine(refine), Error) << "the output may not overwrite the input";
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
  pairs.method = PairMethod::kExhaustive;
  pairs.images = data.mapping_dir;
  pairs.out = (dir / "pairs.txt").string();
  const std::vector<ImagePair> pair_list = RunPairs(pairs);
  const FeatureFileReader features(extract.out);

  for (const std::string matcher : {"nn", "sceneglue"}) {
    MatchOptions one;
    one.pairs = pairs.out;
    one.features = extract.out;
    one.matcher = ParseMatcherKind(matcher);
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
  demo.matcher = MatcherKind::kNearestNeighbor;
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
