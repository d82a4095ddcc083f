#include "pipelines/test_hooks.h"

#include <cstdlib>

namespace sceneglue {

void MaybeAbortForTest(size_t items_done) {
  static const long limit = [] {
    const char* env = std::getenv("SCENEGLUE_TEST_ABORT_AFTER");
    return env ? std::atol(env) : 0L;
  }();
  if (limit > 0 && items_done >= static_cast<size_t>(limit)) std::abort();
}

}  // namespace sceneglue
