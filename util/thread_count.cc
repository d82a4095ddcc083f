#include "util/thread_count.h"

#include <sched.h>

#include <cstdlib>
#include <thread>

#include "util/error.h"

namespace sceneglue {
namespace {

// Positive integer from an environment variable; 0 when unset or empty.
int PositiveEnv(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return 0;
  char* end = nullptr;
  const long parsed = std::strtol(value, &end, 10);
  // OMP_NUM_THREADS may be a list ("4,2" for nested levels): the first counts.
  SG_CHECK(end != value && parsed > 0 && (*end == '\0' || *end == ','), "environment variable ", name, "='", value,
           "' is not a positive thread count");
  return static_cast<int>(parsed);
}

}  // namespace

int AffinityCpuCount() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int count = CPU_COUNT(&set);
    if (count > 0) return count;
  }
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

ThreadCountSource ResolveThreadCount(int requested) {
  SG_CHECK(requested >= 0, "--threads must be >= 0 (0: automatic), got ", requested);
  if (requested > 0) return {requested, "--threads"};
  if (const int omp = PositiveEnv("OMP_NUM_THREADS")) return {omp, "OMP_NUM_THREADS"};
  if (const int slurm = PositiveEnv("SLURM_CPUS_PER_TASK")) return {slurm, "SLURM_CPUS_PER_TASK"};
  return {AffinityCpuCount(), "affinity"};
}

}  // namespace sceneglue
