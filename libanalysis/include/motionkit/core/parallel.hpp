#pragma once
// Deterministic parallel loops: work items are independent and each writes only its own
// result slot, so the output is identical whatever the thread count.

#include <cstddef>
#include <functional>

namespace motionkit {

// The number of threads `requested` means: 0 → all hardware threads (at least 1).
unsigned resolve_threads(unsigned requested);

// Calls body(i) for i in [0, n) on up to `threads` threads (0 = all cores), handing out indices
// dynamically. The first exception thrown by a body is rethrown after all threads stop; the
// remaining indices are then not started.
void parallel_for(size_t n, unsigned threads, const std::function<void(size_t)>& body);

}  // namespace motionkit
