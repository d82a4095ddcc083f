// What the CPU offers for reduced-precision inference.
#pragma once

#include <string>

namespace sceneglue {

// True when /proc/cpuinfo lists AMX-BF16 or AVX512-BF16, i.e. bf16 matmuls run
// natively; elsewhere bf16 is emulated and slower than float32.
bool CpuSupportsBf16();

// The "model name" line of /proc/cpuinfo (e.g. "AMD EPYC"); "unknown CPU" where absent.
// Every timing we print names the CPU it was measured on.
std::string CpuModelName();

}  // namespace sceneglue
