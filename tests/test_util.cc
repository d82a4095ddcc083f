// util/: ParallelFor carries a worker's exception back to the caller; the
// thread count honours --threads, OMP_NUM_THREADS, SLURM_CPUS_PER_TASK and the
// affinity mask, and rejects junk.
#include <gtest/gtest.h>

#include <sys/mman.h>

#include <atomic>
#include <cstdlib>
#include <vector>

#include "util/error.h"
#include "util/parallel_for.h"
#include "util/process_memory.h"
#include "util/sha256.h"
#include "util/statistics.h"
#include "util/thread_count.h"

namespace sceneglue {
namespace {

// FIPS 180-4's examples, a multi-block message, and the digest models/ records for the shipped weights.
TEST(Sha256, StandardVectorsAndTheShippedWeightsManifest) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  const std::string weights = std::string(SCENEGLUE_SOURCE_DIR) + "/models/sceneglue_sift_round15.safetensors";
  EXPECT_EQ(Sha256FileHex(weights), "c6a086635294e02d0093114f614211b00b16a28f594f8073a66952485ef941f6");
  EXPECT_THROW(Sha256FileHex(weights + ".missing"), Error);
}

TEST(ParallelFor, RunsEveryItemOnceAndRethrowsTheFirstError) {
  std::vector<std::atomic<int>> seen(1000);
  ParallelFor(seen.size(), 4, [&](size_t i) { ++seen[i]; });
  for (const auto& s : seen) EXPECT_EQ(s.load(), 1);
  std::atomic<int> done{0};
  try {
    ParallelFor(1000, 4, [&](size_t i) {
      if (i == 17) SG_THROW("item ", i, " is bad");
      ++done;
    });
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "item 17 is bad");
  }
  EXPECT_LT(done.load(), 1000);
  ParallelFor(0, 4, [](size_t) { ADD_FAILURE() << "called for an empty range"; });
}

TEST(ThreadCount, ExplicitThenEnvironmentThenAffinity) {
  unsetenv("OMP_NUM_THREADS");
  unsetenv("SLURM_CPUS_PER_TASK");
  EXPECT_EQ(ResolveThreadCount(3).threads, 3);
  EXPECT_EQ(ResolveThreadCount(0).source, "affinity");
  EXPECT_EQ(ResolveThreadCount(0).threads, AffinityCpuCount());
  setenv("SLURM_CPUS_PER_TASK", "5", 1);
  EXPECT_EQ(ResolveThreadCount(0).threads, 5);
  setenv("OMP_NUM_THREADS", "7,2", 1);  // nested levels: the first counts
  EXPECT_EQ(ResolveThreadCount(0).threads, 7);
  EXPECT_EQ(ResolveThreadCount(0).source, "OMP_NUM_THREADS");
  setenv("OMP_NUM_THREADS", "many", 1);
  EXPECT_THROW(ResolveThreadCount(0), Error);
  EXPECT_THROW(ResolveThreadCount(-1), Error);
  unsetenv("OMP_NUM_THREADS");
  unsetenv("SLURM_CPUS_PER_TASK");
}

// Fresh pages count as minor faults once; touching them again costs none
// (what `bench matcher` reports per pair after its warm-up).
TEST(ProcessMemory, MinorFaultsCountFreshPagesOnce) {
  constexpr size_t kBytes = 32u << 20;
  const long page = sysconf(_SC_PAGESIZE);
  void* memory = mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(memory, MAP_FAILED);
  madvise(memory, kBytes, MADV_NOHUGEPAGE);  // one fault per 4 KB page, not per 2 MB
  auto* bytes = static_cast<volatile char*>(memory);
  const int64_t before = MinorPageFaults();
  ASSERT_GE(before, 0);
  for (size_t i = 0; i < kBytes; i += page) bytes[i] = 1;
  const int64_t after_first = MinorPageFaults();
  for (size_t i = 0; i < kBytes; i += page) bytes[i] = 2;
  const int64_t after_second = MinorPageFaults();
  munmap(memory, kBytes);
  const int64_t pages = static_cast<int64_t>(kBytes / page);
  EXPECT_GE(after_first - before, pages * 9 / 10);
  EXPECT_LE(after_first - before, pages + 64);
  EXPECT_LT(after_second - after_first, 64);
}

TEST(Statistics, F1ScoreIsTheHarmonicMean) {
  EXPECT_DOUBLE_EQ(F1Score(0.5, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(F1Score(1.0, 0.25), 0.4);
  EXPECT_DOUBLE_EQ(F1Score(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(Median({3, 1, 2, 10}), 2.5);
}

}  // namespace
}  // namespace sceneglue
