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

// A pipeline with ordered output: compute(i) for i in [0, n) on up to `threads` threads (0 = all
// cores, indices handed out dynamically) while the calling thread, one of them, runs consume(i)
// in index order as soon as compute(i) is done and computes itself while the next result is not
// ready. compute(i) starts only after consume(i − window) has returned, so a caller keeping
// results in `window` slots (i % window) holds no more.
// No worker waits for a slow neighbour at a chunk boundary, and the consumer's work (writing
// files) overlaps the computing. The first exception thrown by either is rethrown after all
// threads stop; indices not started by then are skipped.
void ordered_for(size_t n, unsigned threads, size_t window, const std::function<void(size_t)>& compute,
                 const std::function<void(size_t)>& consume);

}  // namespace motionkit
