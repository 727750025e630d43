#pragma once
// Vectors of a few hundred megabytes (a 300 m world has 225 million cells)
// cost more in page faults than in filling: the kernel maps and zeroes them
// 4 KiB at a time. reserve_big() asks for transparent huge pages (2 MiB)
// before the first touch, where the kernel offers them on request; elsewhere
// it is an ordinary vector. Contents and results are the same either way.
// ZeroedArray goes one step further for arrays that start all zero: it
// never writes them, so the pages a run never touches cost nothing at all.

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>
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

/// `bytes` of fresh pages from the kernel (they read as zero), with huge
/// pages asked for where available; throws std::bad_alloc when refused.
[[nodiscard]] inline void* map_zeroed(std::size_t bytes) {
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  madvise(p, bytes, MADV_HUGEPAGE);
#endif
  return p;
}

/// n zeros of a trivial type, mapped straight from the kernel (whose fresh
/// pages read as zero) and backed by huge pages where available; a page is
/// only made when something first touches it.
template <class T>
class ZeroedArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  ZeroedArray() = default;
  explicit ZeroedArray(std::size_t n) : n_(n) {
    if (n > 0) p_ = static_cast<T*>(map_zeroed(bytes()));
  }
  ZeroedArray(ZeroedArray&& o) noexcept : p_(std::exchange(o.p_, nullptr)), n_(std::exchange(o.n_, 0)) {}
  ZeroedArray& operator=(ZeroedArray o) noexcept {
    std::swap(p_, o.p_);
    std::swap(n_, o.n_);
    return *this;
  }
  ~ZeroedArray() {
    if (p_ != nullptr) munmap(p_, bytes());
  }

  [[nodiscard]] T& operator[](std::size_t i) { return p_[i]; }
  [[nodiscard]] const T& operator[](std::size_t i) const { return p_[i]; }
  [[nodiscard]] std::size_t size() const { return n_; }

 private:
  [[nodiscard]] std::size_t bytes() const { return n_ * sizeof(T); }
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

}  // namespace swarmex
