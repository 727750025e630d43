#pragma once
// A vector's elements left uninitialised where it grows.

#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace swarmex {

/// An allocator that leaves the elements a vector grows by uninitialised
/// (for trivial types): a vector sized for the most a writer may write,
/// and cut to what it wrote, costs no clearing (a scan's cells, range
/// sharing's offers). (C++20: std::allocator has no rebind, so the
/// vector's allocator stays this one.)
template <class T>
struct NoInitAllocator : std::allocator<T> {
  NoInitAllocator() = default;
  template <class U>
  NoInitAllocator(const NoInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) noexcept(std::is_nothrow_constructible_v<U, Args...>) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

}  // namespace swarmex
