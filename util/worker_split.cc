#include "util/worker_split.h"

#include <cstdlib>
#include <filesystem>

#include "util/error.h"

namespace sceneglue {
namespace {

constexpr uint64_t kFnvOffset = 14695981039346656037ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

bool ParseInt(const std::string& text, long* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtol(text.c_str(), &end, 10);
  return end != text.c_str() && *end == '\0';
}

// A non-negative integer from the environment; -1 when unset.
long EnvInt(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return -1;
  long parsed = 0;
  SG_CHECK(ParseInt(value, &parsed) && parsed >= 0, "--worker auto: ", name, "='", value, "' is not an integer >= 0");
  return parsed;
}

WorkerSlot Checked(long index, long count, const std::string& source) {
  SG_CHECK(count >= 1 && index >= 0 && index < count, "--worker ", source, ": worker ", index, " of ", count,
           " (need 0 <= K < N)");
  WorkerSlot slot;
  slot.index = static_cast<int>(index);
  slot.count = static_cast<int>(count);
  slot.source = source;
  return slot;
}

WorkerSlot FromLauncher() {
  const long array_id = EnvInt("SLURM_ARRAY_TASK_ID");
  if (array_id >= 0) {
    const long min = EnvInt("SLURM_ARRAY_TASK_MIN"), max = EnvInt("SLURM_ARRAY_TASK_MAX");
    const long count = EnvInt("SLURM_ARRAY_TASK_COUNT");
    const long first = min >= 0 ? min : 0;
    const long n = count >= 0 ? count : (max >= 0 ? max - first + 1 : -1);
    SG_CHECK(n > 0,
             "--worker auto: SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor "
             "SLURM_ARRAY_TASK_MAX (array ids must be contiguous: --array=0-3)");
    return Checked(array_id - first, n, "auto (Slurm array task " + std::to_string(array_id) + ")");
  }
  const struct {
    const char *rank, *size, *name;
  } launchers[] = {{"SLURM_PROCID", "SLURM_NTASKS", "srun"},
                   {"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE", "Open MPI"},
                   {"PMI_RANK", "PMI_SIZE", "PMI"}};
  for (const auto& l : launchers) {
    const long rank = EnvInt(l.rank), size = EnvInt(l.size);
    if (rank >= 0 && size >= 1) return Checked(rank, size, std::string("auto (") + l.name + " rank)");
  }
  SG_THROW(
      "--worker auto: no launcher variables found (SLURM_ARRAY_TASK_ID, SLURM_PROCID/SLURM_NTASKS, "
      "OMPI_COMM_WORLD_RANK/SIZE, PMI_RANK/PMI_SIZE); give --worker K/N");
}

}  // namespace

uint64_t StableHash(const std::string& key) {
  uint64_t h = kFnvOffset;
  for (unsigned char c : key) {
    h ^= c;
    h *= kFnvPrime;
  }
  return h;
}

bool WorkerSlot::Owns(const std::string& key) const {
  return count <= 1 || static_cast<int>(StableHash(key) % static_cast<uint64_t>(count)) == index;
}

std::string WorkerSlot::WorkerOutputPath(const std::string& output_path) const {
  const std::filesystem::path p(output_path);
  return (p.parent_path() /
          (p.stem().string() + ".w" + std::to_string(index) + "of" + std::to_string(count) + p.extension().string()))
      .string();
}

WorkerSlot ParseWorkerSlot(const std::string& spec) {
  if (spec.empty() || spec == "1" || spec == "0/1") return WorkerSlot{};
  if (spec == "auto") return FromLauncher();
  const size_t slash = spec.find('/');
  long index = 0, count = 0;
  SG_CHECK(
      slash != std::string::npos && ParseInt(spec.substr(0, slash), &index) && ParseInt(spec.substr(slash + 1), &count),
      "--worker '", spec, "': expected K/N (worker K of N, K from 0) or auto");
  return Checked(index, count, spec);
}

}  // namespace sceneglue
