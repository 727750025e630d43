#pragma once
// Parallel loops over robots. Results never depend on how work is split:
// inside a loop, iteration i writes only slot i.

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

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

/// Tells the core that this thread is spinning.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

/// Fetches the cache line at `p` to be written soon (PREFETCHW, where the
/// processor has it; else nothing): for a locked add, which lets no later
/// load or store start before it, so that the adds of a loop do not wait
/// for their lines one after another.
inline void prefetch_for_write(const void* p) {
#if defined(__x86_64__) || defined(__i386__)
  static const bool have = __builtin_cpu_supports("prfchw") != 0;
  if (have) asm volatile("prefetchw %0" : : "m"(*static_cast<const char*>(p)));
#else
  __builtin_prefetch(p, 1);
#endif
}

/// Waits for a result spun before the thread gives its core up.
inline constexpr int kSpinsBeforeYield = 4096;  // (a pause is tens of cycles)

/// Runs produce(i) for every i in [0, n) on all threads and consume(i) on the
/// calling thread in index order, each as soon as produce(i) has finished
/// (the caller produces too while it waits). The same as producing all and
/// then consuming all in order, with the two overlapped: for a serial step
/// that must take results in a fixed order.
template <class P, class C>
void produce_consume_in_order(int n, P&& produce, C&& consume) {
  std::atomic<int> next{0};
  std::vector<std::atomic<bool>> ready(static_cast<std::size_t>(n));
  auto take_one = [&] {
    const int k = next.fetch_add(1, std::memory_order_relaxed);
    if (k >= n) return false;
    produce(k);
    ready[static_cast<std::size_t>(k)].store(true, std::memory_order_release);
    return true;
  };
  tbb::task_group helpers;
  const int others = std::min(n, tbb::this_task_arena::max_concurrency()) - 1;
  for (int h = 0; h < others; ++h) helpers.run([&] { while (take_one()) {} });
  for (int i = 0; i < n; ++i) {
    // i is being produced elsewhere: a scan takes microseconds, and giving
    // the core up (a system call, slow in a virtual machine) would often
    // make the wait longer than the scan; spin a while first
    for (int spins = 0; !ready[static_cast<std::size_t>(i)].load(std::memory_order_acquire);) {
      if (take_one()) continue;
      if (++spins < kSpinsBeforeYield) {
        cpu_relax();
      } else {
        std::this_thread::yield();
      }
    }
    consume(i);
  }
  helpers.wait();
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
