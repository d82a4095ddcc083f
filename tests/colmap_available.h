// Whether the `colmap` binary can be run here (tests that need it skip otherwise).
#pragma once

#include "colmap_bridge/colmap_runner.h"
#include "util/error.h"

namespace sceneglue::testing {

inline bool HaveColmap() {
  try {
    ColmapRunner runner(ColmapRunnerOptions{});
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace sceneglue::testing
