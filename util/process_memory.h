// Resident memory of this process (Linux /proc/self/statm), for logs that
// must show whether a long run's memory stays flat.
#pragma once

#include <cstdint>

namespace sceneglue {

// Resident set size in bytes; -1 where /proc is unavailable.
int64_t ResidentMemoryBytes();

// The peak resident set size so far (VmHWM of /proc/self/status) in bytes; -1
// where /proc is unavailable.
int64_t PeakResidentMemoryBytes();

}  // namespace sceneglue
