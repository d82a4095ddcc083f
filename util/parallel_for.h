// Runs fn(i) for i in [0, count) on `threads` threads and carries the first
// exception back to the caller (the other workers stop taking new items), so
// a failing item is an Error for the user, never std::terminate.
#pragma once

#include <cstddef>
#include <functional>

namespace sceneglue {

// threads <= 0: util/thread_count.h's default. Rethrows the first exception
// after every thread has joined; items already started finish.
void ParallelFor(size_t count, int threads, const std::function<void(size_t)>& fn);

}  // namespace sceneglue
