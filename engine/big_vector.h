#pragma once
// Vectors of a few hundred megabytes (a 300 m world has 225 million cells)
// cost more in page faults than in filling: the kernel maps and zeroes them
// 4 KiB at a time. reserve_big() asks for transparent huge pages (2 MiB)
// before the first touch, where the kernel offers them on request; elsewhere
// it is an ordinary vector. Contents and results are the same either way.

#include <sys/mman.h>

#include <cstdint>
#include <vector>

namespace swarmex {

/// Reserves room for n elements in the empty vector v and, for a large
/// block, asks for huge pages before anything touches it.
template <class T>
void reserve_big(std::vector<T>& v, std::size_t n) {
  v.reserve(n);  // large blocks come straight from mmap, not yet touched
#ifdef MADV_HUGEPAGE
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t bytes = n * sizeof(T);
  if (bytes >= 8 * kHuge) {
    constexpr std::uintptr_t kPage = 4096;
    const auto begin = (reinterpret_cast<std::uintptr_t>(v.data()) + kPage - 1) & ~(kPage - 1);
    const auto end = reinterpret_cast<std::uintptr_t>(v.data()) + bytes;
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
#endif
}

/// A vector of n copies of value, backed by huge pages where available.
template <class T>
[[nodiscard]] std::vector<T> big_vector(std::size_t n, const T& value) {
  std::vector<T> v;
  reserve_big(v, n);
  v.assign(n, value);
  return v;
}

}  // namespace swarmex
