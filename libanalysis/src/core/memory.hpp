#pragma once
// Internal: transparent huge pages for large buffers. A first write to a fresh 4 KB page costs
// a page fault, and on virtual machines a fault costs microseconds: a 10⁶-sample trial touches
// ≈ 300 MB of solver buffers, outputs and I/O copies, ≈ 75,000 faults, which took longer than
// the solve itself (bench/RESULTS.md). Where transparent huge pages are enabled for advised
// ranges (Linux's "madvise" mode, Debian's default), the kernel backs them with 2 MB pages.

#include <cstddef>

namespace motionkit::detail {

// Advises huge pages for the 2 MB-aligned interior of [data, data + bytes). Call it before the
// buffer is first written. Buffers under 4 MB are left alone (no page would be saved); where
// the advice is unavailable or refused nothing changes.
void prefer_huge_pages(void* data, std::size_t bytes);

// The same for a contiguous container or Eigen object (data(), size()).
template <class Buffer>
void prefer_huge_pages(Buffer& buffer) {
  prefer_huge_pages(static_cast<void*>(buffer.data()), static_cast<std::size_t>(buffer.size()) * sizeof(*buffer.data()));
}

// dst = src for Eigen objects, dst sized to src and advised before the copy writes it.
template <class Destination, class Source>
void assign_advised(Destination& dst, const Source& src) {
  dst.resize(src.rows(), src.cols());
  prefer_huge_pages(dst);
  dst = src;
}

}  // namespace motionkit::detail
