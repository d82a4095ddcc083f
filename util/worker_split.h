// Deterministic work split over cluster workers: `--worker K/N` (K in
// 0..N-1) or `--worker auto`, which reads K/N from the launcher's variables:
// a Slurm array job (SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_COUNT or
// MIN/MAX), `srun` (SLURM_PROCID / SLURM_NTASKS), Open MPI
// (OMPI_COMM_WORLD_RANK / _SIZE) or PMI (PMI_RANK / PMI_SIZE). Items are
// assigned by a hash of their key, so adding items to a list never moves the
// existing ones to another worker (a rerun only does what is new).
#pragma once

#include <cstdint>
#include <string>

namespace sceneglue {

struct WorkerSlot {
  int index = 0;  // K, 0-based
  int count = 1;  // N; 1: no split
  std::string source = "single process";

  bool IsSplit() const { return count > 1; }
  // Whether the item with this key belongs to this worker (stable hash of the key).
  bool Owns(const std::string& key) const;
  // "<stem>.w<K>of<N><ext>" beside `output_path` (`matches.h5` -> `matches.w2of4.h5`): each worker's own output.
  std::string WorkerOutputPath(const std::string& output_path) const;
  std::string ToString() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "" or "1" -> single process; "K/N"; "auto" (launcher variables; an Error
// lists them when none is set). Throws Error for K >= N, N < 1 or junk.
WorkerSlot ParseWorkerSlot(const std::string& spec);

// FNV-1a 64-bit of the key: the same on every machine and build.
uint64_t StableHash(const std::string& key);

}  // namespace sceneglue
