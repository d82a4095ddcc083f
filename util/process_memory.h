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

// Page faults of this process so far that needed no I/O (getrusage's
// ru_minflt): each is a page the process touched for the first time, so a
// loop whose count does not grow reuses memory it already has.
int64_t MinorPageFaults();

}  // namespace sceneglue
