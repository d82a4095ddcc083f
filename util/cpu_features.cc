#include "util/cpu_features.h"

#include <fstream>
#include <string>

namespace sceneglue {

bool CpuSupportsBf16() {
  static const bool supported = [] {
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line;
    while (std::getline(cpuinfo, line)) {
      if (line.rfind("flags", 0) != 0) continue;
      return line.find(" amx_bf16") != std::string::npos ||
             line.find(" avx512_bf16") != std::string::npos;
    }
    return false;
  }();
  return supported;
}

}  // namespace sceneglue
