#pragma once
// Parallel loops over robots. Results never depend on how work is split:
// inside a loop, iteration i writes only slot i.

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

namespace swarmex {

/// Runs f(i) for i in [0, n): in parallel chunks of at least `grain`, or
/// inline when there is no more than one chunk of work.
template <class F>
void for_each_index(int n, int grain, F&& f) {
  if (n <= grain) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, n, grain), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) f(i);
  });
}

/// Worker threads for `requested` (0: one per core).
inline int thread_count(int requested) {
  return requested > 0 ? requested
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs f() with exactly `threads` worker threads available to it (more than
/// the machine has cores, if asked), and returns what f returns.
template <class F>
auto with_threads(int threads, F&& f) {
  const int n = thread_count(threads);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(n));
  tbb::task_arena arena(n);
  return arena.execute(std::forward<F>(f));
}

}  // namespace swarmex
