// Scale-out: the deterministic worker split, `extract` / `match` as N workers
// and `sceneglue merge` against one process (equal features, equal matches,
// equal database rows), a killed worker rerun, a rerun after adding pairs
// (only the new ones are matched, finished files are untouched), and the real
// launchers: `mpirun -np 2` (Open MPI) and a 2-task Slurm array job on a
// one-node cluster started here (scripts/cluster/local_slurm.sh).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "colmap_bridge/database.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "pairs/pair_file.h"
#include "storage/h5_file.h"
#include "tests/cli_runner.h"
#include "tests/test_paths.h"
#include "util/error.h"
#include "util/worker_split.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;
using testing::RunShell;

std::string Images() { return (testing::SharedDir() / "data/sacre_coeur/mapping").string(); }

bool HaveData() { return fs::is_directory(Images()); }

// features.h5 and the 45 exhaustive pairs of sacre_coeur, made once by one process.
struct Reference {
  fs::path dir;
  std::string features, pairs, matches;
};
const Reference& SingleProcess() {
  static const Reference r = [] {
    Reference ref;
    ref.dir = testing::ScratchDir("scale_out_reference");
    ref.features = (ref.dir / "features.h5").string();
    ref.pairs = (ref.dir / "pairs.txt").string();
    ref.matches = (ref.dir / "matches.h5").string();
    RunCli("extract --images " + Images() + " --max-keypoints 512 --out " + ref.features);
    RunCli("pairs exhaustive --images " + Images() + " --out " + ref.pairs);
    RunCli("match --pairs " + ref.pairs + " --features " + ref.features + " --matcher nn --ratio 0.8 --out " +
           ref.matches);
    return ref;
  }();
  return r;
}

std::string MatchArgs(const std::string& pairs, const std::string& out) {
  return "match --pairs " + pairs + " --features " + SingleProcess().features + " --matcher nn --ratio 0.8 --out " +
         out;
}

// Every pair of `pairs` has the same matches in both files (indices exactly, scores to 1e-5).
void ExpectSameMatches(const std::string& expected, const std::string& actual, const std::string& pairs) {
  const FeatureFileReader features(SingleProcess().features);
  const H5File a(expected, H5Mode::kReadOnly), b(actual, H5Mode::kReadOnly);
  size_t compared = 0;
  for (const auto& [n0, n1] : ReadPairsFile(pairs)) {
    const size_t k0 = features.Read(n0).Size(), k1 = features.Read(n1).Size();
    const auto ma = ReadPairMatches(a, n0, n1, k0, k1), mb = ReadPairMatches(b, n0, n1, k0, k1);
    ASSERT_TRUE(ma && mb) << n0 << " " << n1;
    EXPECT_EQ(ma->matches0, mb->matches0) << n0 << " " << n1;
    ASSERT_EQ(ma->scores0.size(), mb->scores0.size());
    for (size_t i = 0; i < ma->scores0.size(); ++i) EXPECT_NEAR(ma->scores0[i], mb->scores0[i], 1e-5);
    ++compared;
  }
  EXPECT_GT(compared, 0u);
}

// The single-writer import of `matches` gives the same database rows as that of one process.
void ExpectSameDatabaseRows(const std::string& matches, const fs::path& dir) {
  const Reference& ref = SingleProcess();
  for (const auto& [m, db] : {std::pair{ref.matches, dir / "ref.db"}, std::pair{matches, dir / "merged.db"}}) {
    const auto r = RunCli("import --database " + db.string() + " --features " + ref.features + " --matches " + m +
                          " --pairs " + ref.pairs);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  ColmapDatabase a((dir / "ref.db").string()), b((dir / "merged.db").string());
  ASSERT_EQ(a.ReadMatchPairIds().size(), 45u);
  ASSERT_EQ(a.ReadMatchPairIds(), b.ReadMatchPairIds());
  for (const ImagePairId id : a.ReadMatchPairIds()) {
    const auto [i, j] = ImageIdsFromPairId(id);
    EXPECT_EQ(a.ReadMatches(i, j), b.ReadMatches(i, j));
  }
  for (const DatabaseImage& image : a.ReadImages()) {
    EXPECT_EQ(a.ReadKeypoints(image.image_id)->data, b.ReadKeypoints(image.image_id)->data) << image.name;
  }
}

std::string FileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(WorkerSlot, ParsesSpecsAndLauncherVariables) {
  EXPECT_FALSE(ParseWorkerSlot("").IsSplit());
  const WorkerSlot w = ParseWorkerSlot("2/4");
  EXPECT_EQ(w.index, 2);
  EXPECT_EQ(w.count, 4);
  EXPECT_EQ(w.WorkerOutputPath("out/matches.h5"), "out/matches.w2of4.h5");
  for (const char* bad : {"4/4", "-1/2", "x/2", "3", "auto/2", "2/0"}) EXPECT_THROW(ParseWorkerSlot(bad), Error) << bad;
  // Every key belongs to exactly one worker, and the split is near even.
  std::vector<size_t> counts(4);
  for (int i = 0; i < 4000; ++i) {
    int owners = 0;
    for (int k = 0; k < 4; ++k) {
      const bool owns = ParseWorkerSlot(std::to_string(k) + "/4").Owns("key" + std::to_string(i));
      owners += owns;
      counts[k] += owns;
    }
    ASSERT_EQ(owners, 1);
  }
  for (size_t c : counts) EXPECT_NEAR(static_cast<double>(c), 1000.0, 120.0);

  const char* vars[] = {"SLURM_ARRAY_TASK_ID",
                        "SLURM_ARRAY_TASK_COUNT",
                        "SLURM_ARRAY_TASK_MIN",
                        "SLURM_ARRAY_TASK_MAX",
                        "SLURM_PROCID",
                        "SLURM_NTASKS",
                        "OMPI_COMM_WORLD_RANK",
                        "OMPI_COMM_WORLD_SIZE",
                        "PMI_RANK",
                        "PMI_SIZE"};
  for (const char* v : vars) unsetenv(v);
  EXPECT_THROW(ParseWorkerSlot("auto"), Error);  // no launcher: an error, never a silent single process
  setenv("PMI_RANK", "1", 1);
  setenv("PMI_SIZE", "3", 1);
  EXPECT_EQ(ParseWorkerSlot("auto").ToString(), "1/3");
  setenv("OMPI_COMM_WORLD_RANK", "0", 1);
  setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  EXPECT_EQ(ParseWorkerSlot("auto").ToString(), "0/2");  // Open MPI before PMI
  setenv("SLURM_ARRAY_TASK_ID", "7", 1);
  setenv("SLURM_ARRAY_TASK_MIN", "5", 1);
  setenv("SLURM_ARRAY_TASK_MAX", "8", 1);
  EXPECT_EQ(ParseWorkerSlot("auto").ToString(), "2/4");  // array ids 5..8
  setenv("SLURM_ARRAY_TASK_COUNT", "x", 1);
  EXPECT_THROW(ParseWorkerSlot("auto"), Error);
  for (const char* v : vars) unsetenv(v);
}

TEST(ScaleOut, TwoWorkersAndMergeEqualOneProcess) {
  if (!HaveData()) GTEST_SKIP() << "../shared/data/sacre_coeur not found";
  const Reference& ref = SingleProcess();
  const fs::path dir = testing::ScratchDir("scale_out_two");
  const std::string features = (dir / "features.h5").string(), matches = (dir / "matches.h5").string();
  for (int k = 0; k < 2; ++k) {
    const auto r = RunCli("extract --images " + Images() + " --max-keypoints 512 --worker " + std::to_string(k) +
                          "/2 --out " + features);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  auto merged = RunCli("merge --out " + features + " --workers 2 --images " + Images());
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  {
    const FeatureFileReader a(ref.features), b(features);
    ASSERT_EQ(b.ImageNames().size(), a.ImageNames().size());
    for (const std::string& name : a.ImageNames()) EXPECT_EQ(a.Read(name).keypoints, b.Read(name).keypoints) << name;
  }
  for (int k = 0; k < 2; ++k) {
    const auto r = RunCli(MatchArgs(ref.pairs, matches) + " --worker " + std::to_string(k) + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  // Before the merge a check against the pair list passes only with every worker.
  merged = RunCli("merge --out " + matches + " --workers 2 --pairs " + ref.pairs);
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_NE(merged.output.find("45 pairs (45 new)"), std::string::npos) << merged.output;
  ExpectSameMatches(ref.matches, matches, ref.pairs);
  ExpectSameDatabaseRows(matches, dir);
  // A missing worker is named.
  const auto missing = RunCli("merge --out " + (dir / "none.h5").string() + " --workers 2");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("none.w0of2.h5"), std::string::npos) << missing.output;
}

TEST(ScaleOut, AKilledWorkerRerunGivesTheSameMerge) {
  if (!HaveData()) GTEST_SKIP() << "../shared/data/sacre_coeur not found";
  const Reference& ref = SingleProcess();
  const fs::path dir = testing::ScratchDir("scale_out_kill");
  const std::string matches = (dir / "matches.h5").string();
  const auto killed =
      RunCli(MatchArgs(ref.pairs, matches) + " --worker 0/2 --shard-size 2", "SCENEGLUE_TEST_ABORT_AFTER=5");
  EXPECT_NE(killed.exit_code, 0) << killed.output;
  EXPECT_FALSE(fs::exists(dir / "matches.w0of2.h5"));  // complete or absent
  for (int k = 0; k < 2; ++k)
    ASSERT_EQ(RunCli(MatchArgs(ref.pairs, matches) + " --worker " + std::to_string(k) + "/2").exit_code, 0);
  ASSERT_EQ(RunCli("merge --out " + matches + " --workers 2 --pairs " + ref.pairs).exit_code, 0);
  ExpectSameMatches(ref.matches, matches, ref.pairs);
}

TEST(ScaleOut, ARerunWithMorePairsMatchesOnlyTheNewOnesAndKeepsFinishedFiles) {
  if (!HaveData()) GTEST_SKIP() << "../shared/data/sacre_coeur not found";
  const Reference& ref = SingleProcess();
  const fs::path dir = testing::ScratchDir("scale_out_more");
  const std::string matches = (dir / "matches.h5").string();
  const std::vector<ImagePair> all = ReadPairsFile(ref.pairs);
  const std::vector<ImagePair> first(all.begin(), all.begin() + 30);
  WritePairsFile((dir / "first.txt").string(), first);
  for (int k = 0; k < 2; ++k)
    ASSERT_EQ(
        RunCli(MatchArgs((dir / "first.txt").string(), matches) + " --worker " + std::to_string(k) + "/2").exit_code,
        0);
  ASSERT_EQ(RunCli("merge --out " + matches + " --workers 2").exit_code, 0);
  const std::string w0 = FileBytes(dir / "matches.w0of2.h5"), w1 = FileBytes(dir / "matches.w1of2.h5");
  // All 45 pairs now: each worker matches only its new pairs, into a new segment.
  size_t matched = 0;
  for (int k = 0; k < 2; ++k) {
    const auto r = RunCli(MatchArgs(ref.pairs, matches) + " --worker " + std::to_string(k) + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const size_t at = r.output.find("matching ");
    ASSERT_NE(at, std::string::npos) << r.output;
    matched += std::stoul(r.output.substr(at + 9));
  }
  EXPECT_EQ(matched, all.size() - first.size());
  EXPECT_EQ(FileBytes(dir / "matches.w0of2.h5"), w0);  // finished files are never rewritten
  EXPECT_EQ(FileBytes(dir / "matches.w1of2.h5"), w1);
  const auto merged = RunCli("merge --out " + matches + " --workers 2 --pairs " + ref.pairs);
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_NE(merged.output.find("45 pairs (15 new)"), std::string::npos) << merged.output;
  ExpectSameMatches(ref.matches, matches, ref.pairs);
  // Nothing new: each worker says so and writes nothing.
  const auto again = RunCli(MatchArgs(ref.pairs, matches) + " --worker 0/2");
  EXPECT_NE(again.output.find("are in 2 segment(s)"), std::string::npos) << again.output;
  // Other options into the same worker outputs are refused, naming both.
  const auto other = RunCli("match --pairs " + ref.pairs + " --features " + ref.features +
                            " --matcher nn --ratio 0.9 --out " + (dir / "other.h5").string());
  ASSERT_EQ(other.exit_code, 0) << other.output;
  const auto clash = RunCli("match --pairs " + ref.pairs + " --features " + ref.features +
                            " --matcher nn --ratio 0.8 --out " + (dir / "other.h5").string());
  EXPECT_EQ(clash.exit_code, 1) << clash.output;
  EXPECT_NE(clash.output.find("ratio=0.9"), std::string::npos) << clash.output;
}

// colmap-match as two workers (the database only read) and one writer.
TEST(ScaleOut, ColmapMatchWorkersAndASingleWriterEqualOneProcess) {
  if (!HaveData()) GTEST_SKIP() << "../shared/data/sacre_coeur not found";
  if (RunShell("command -v colmap").exit_code != 0) GTEST_SKIP() << "colmap not installed";
  const fs::path dir = testing::ScratchDir("scale_out_colmap");
  const std::string one = (dir / "one.db").string(), split = (dir / "split.db").string();
  const auto extracted = RunShell("colmap feature_extractor --database_path " + one + " --image_path " + Images() +
                                  " --SiftExtraction.use_gpu 0 --SiftExtraction.max_num_features 512");
  ASSERT_EQ(extracted.exit_code, 0) << extracted.output;
  fs::copy_file(one, split);
  const std::string args = " --exhaustive --matcher nn --verification ours";
  ASSERT_EQ(RunCli("colmap-match --database_path " + one + args).exit_code, 0);
  const std::string before = FileBytes(split);
  for (int k = 0; k < 2; ++k) {
    const auto r = RunCli("colmap-match --database_path " + split + args + " --worker " + std::to_string(k) + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  EXPECT_EQ(FileBytes(split), before);  // workers never write the database
  const auto w = RunCli("colmap-match --database_path " + split + args + " --merge_workers 2");
  ASSERT_EQ(w.exit_code, 0) << w.output;
  ColmapDatabase a(one), b(split);
  ASSERT_EQ(a.ReadMatchPairIds().size(), 45u);
  ASSERT_EQ(a.ReadMatchPairIds(), b.ReadMatchPairIds());
  for (const ImagePairId id : a.ReadMatchPairIds()) {
    const auto [i, j] = ImageIdsFromPairId(id);
    EXPECT_EQ(a.ReadMatches(i, j), b.ReadMatches(i, j));
  }
  EXPECT_EQ(b.NumRows("two_view_geometries"), 45u);
}

TEST(ScaleOut, MpirunTwoRanksThenMerge) {
  if (!HaveData()) GTEST_SKIP() << "../shared/data/sacre_coeur not found";
  if (RunShell("command -v mpirun").exit_code != 0) GTEST_SKIP() << "mpirun not installed (openmpi-bin)";
  const Reference& ref = SingleProcess();
  const fs::path dir = testing::ScratchDir("scale_out_mpi");
  const std::string matches = (dir / "matches.h5").string();
  const auto r = RunShell("mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SCENEGLUE_CLI_PATH) + " " +
                          MatchArgs(ref.pairs, matches) + " --worker auto");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Open MPI rank"), std::string::npos) << r.output;
  ASSERT_EQ(RunCli("merge --out " + matches + " --workers 2 --pairs " + ref.pairs).exit_code, 0);
  ExpectSameMatches(ref.matches, matches, ref.pairs);
  ExpectSameDatabaseRows(matches, dir);
}

TEST(ScaleOut, SlurmArrayJobThenMerge) {
  if (!HaveData()) GTEST_SKIP() << "../shared/data/sacre_coeur not found";
  if (geteuid() != 0) GTEST_SKIP() << "a local Slurm cluster needs root";
  if (RunShell("command -v slurmctld && command -v slurmd && command -v sbatch && command -v munged").exit_code != 0) {
    GTEST_SKIP() << "Slurm or munge not installed (bash scripts/setup.sh installs them)";
  }
  const Reference& ref = SingleProcess();
  const fs::path dir = testing::ScratchDir("scale_out_slurm");
  const std::string cluster = (dir / "cluster").string();
  const std::string script = std::string(SCENEGLUE_SOURCE_DIR) + "/scripts/cluster/local_slurm.sh";
  const auto started = RunShell("bash " + script + " start " + cluster);
  ASSERT_EQ(started.exit_code, 0) << started.output;
  const std::string matches = (dir / "matches.h5").string();
  std::ofstream(dir / "job.sh") << "#!/bin/bash\nexec " << SCENEGLUE_CLI_PATH << " " << MatchArgs(ref.pairs, matches)
                                << " --worker auto\n";
  const std::string env = "SLURM_CONF=" + cluster + "/slurm.conf ";
  const auto job = RunShell("cd " + dir.string() + " && " + env + "sbatch --array=0-1 --wait -o " +
                            (dir / "task_%a.log").string() + " " + (dir / "job.sh").string());
  const auto stopped = RunShell("bash " + script + " stop " + cluster);
  ASSERT_EQ(job.exit_code, 0) << job.output << RunShell("cat " + (dir / "task_*.log").string()).output;
  EXPECT_EQ(stopped.exit_code, 0) << stopped.output;
  EXPECT_NE(RunShell("cat " + (dir / "task_1.log").string()).output.find("Slurm array task 1"), std::string::npos);
  ASSERT_EQ(RunCli("merge --out " + matches + " --workers 2 --pairs " + ref.pairs).exit_code, 0);
  ExpectSameMatches(ref.matches, matches, ref.pairs);
  ExpectSameDatabaseRows(matches, dir);
}

}  // namespace
}  // namespace sceneglue
