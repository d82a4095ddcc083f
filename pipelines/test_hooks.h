// Test hook of the resumable pipelines: when $SCENEGLUE_TEST_ABORT_AFTER is
// N > 0, long-running steps call std::abort() after their N-th finished item,
// to exercise resumption.
#pragma once

#include <cstddef>

namespace sceneglue {

void MaybeAbortForTest(size_t items_done);

}  // namespace sceneglue
