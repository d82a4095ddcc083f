// How many compute threads a process should use. libtorch defaults to one
// intra-op thread on some VMs, which halves throughput on two cores, so every
// stage resolves its count here: an explicit request wins, then
// OMP_NUM_THREADS, then SLURM_CPUS_PER_TASK (a Slurm task's allocation), then
// the CPUs this process may run on (its affinity mask, so `taskset` and
// cgroup-pinned ranks or a background trainer don't oversubscribe).
#pragma once

#include <string>

namespace sceneglue {

struct ThreadCountSource {
  int threads = 1;
  std::string source;  // "--threads", "OMP_NUM_THREADS", "SLURM_CPUS_PER_TASK" or "affinity"
};

// `requested` > 0 is used as is; 0 means the default above. Throws Error for
// a negative request or an environment value that is not a positive integer.
ThreadCountSource ResolveThreadCount(int requested);

// The CPUs in this process's affinity mask (>= 1).
int AffinityCpuCount();

}  // namespace sceneglue
