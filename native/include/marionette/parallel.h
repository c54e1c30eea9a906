#pragma once
// The one way Marionette's kernels run on several cores: TBB's shared pool.
//
// Why TBB and not OpenMP: Blender runs its depsgraph on TBB, and the same
// libtbb is loaded once per process, so our kernels borrow Blender's workers
// instead of bringing a second team. Blender 3.4 also links libgomp itself and
// reads OMP_WAIT_POLICY before any add-on runs, so OpenMP workers spun after
// each of our kernels while Blender's evaluation that follows wanted the same
// two cores: measured here, a 100k-vertex FFD evaluation took 12.7 ms that way
// and 10.2 ms with passive OpenMP threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstddef>

namespace marionette {

// Where the per-vertex deform kernels (FFD, cage deform, skinning) go to two
// threads. Measured inside Blender at 10k vertices (a control moved -> the
// evaluated mesh): FFD 0.05-0.09 ms less end to end, cage deform 0.93 -> 0.60
// ms, LBS 0.19 -> 0.12 ms (DQS 0.31 -> 0.17); at 2.5k the FFD was level.
constexpr std::ptrdiff_t kDeformParallelMin = 4096;

// body(begin, end) over consecutive chunks covering [0, n): in parallel when
// n >= serial_below (below it one core finishes before a second would start),
// else as one call body(0, n). Chunks hold about `grain` items (TBB splits ranges
// larger than it).
template <typename F>
void parallel_chunks(std::ptrdiff_t n, std::ptrdiff_t serial_below, F&& body, std::ptrdiff_t grain = 1024) {
  if (n <= 0) return;
  if (n < serial_below) {
    body(std::ptrdiff_t(0), n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::ptrdiff_t>(0, n, std::max<std::ptrdiff_t>(1, grain)),
                    [&](const tbb::blocked_range<std::ptrdiff_t>& r) { body(r.begin(), r.end()); });
}

// body(i) for every i in [0, n), as parallel_chunks.
template <typename F>
void parallel_for(std::ptrdiff_t n, std::ptrdiff_t serial_below, F&& body, std::ptrdiff_t grain = 1024) {
  parallel_chunks(
      n, serial_below,
      [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i) body(i);
      },
      grain);
}

// The smallest i in [0, n) for which ok(i) is false, or -1. ok must not throw
// (a kernel validates inside its loop and reports after it).
template <typename F>
std::ptrdiff_t parallel_first_failure(std::ptrdiff_t n, std::ptrdiff_t serial_below, F&& ok,
                                      std::ptrdiff_t grain = 1024) {
  std::atomic<std::ptrdiff_t> first{n};
  parallel_chunks(
      n, serial_below,
      [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i)
          if (!ok(i)) {
            std::ptrdiff_t seen = first.load(std::memory_order_relaxed);
            while (i < seen && !first.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
            }
            return;  // later items of this chunk can't be earlier failures
          }
      },
      grain);
  const std::ptrdiff_t f = first.load();
  return f == n ? -1 : f;
}

}  // namespace marionette
