#include "engine/slab_pool.h"

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

using namespace swarmex;

namespace {
// a pool of its own, so other tests' tiles do not count
using Pool = SlabPool<48>;

void fill(void* p, std::uint8_t v) { std::memset(p, v, 48); }
bool holds(const void* p, std::uint8_t v) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  for (int i = 0; i < 48; ++i)
    if (b[i] != v) return false;
  return true;
}
}  // namespace

TEST_CASE("slab pool blocks are distinct, aligned, reused, and survive frees on other threads",
          "[slab_pool]") {
  // more blocks than one 2 MiB chunk holds, so carving crosses chunks
  constexpr int n = 60000;
  std::vector<void*> blocks;
  for (int i = 0; i < n; ++i) {
    blocks.push_back(Pool::allocate());
    fill(blocks.back(), static_cast<std::uint8_t>(i));
  }
  std::set<std::uintptr_t> addresses;
  for (int i = 0; i < n; ++i) {
    const auto a = reinterpret_cast<std::uintptr_t>(blocks[i]);
    CHECK(a % alignof(std::max_align_t) == 0);
    addresses.insert(a);
    REQUIRE(holds(blocks[i], static_cast<std::uint8_t>(i)));  // no two blocks overlap
  }
  CHECK(addresses.size() == n);
#ifndef SWARMEX_SLAB_POOL_OFF
  const std::size_t mapped = Pool::mapped_bytes();
  CHECK(mapped >= std::size_t{n} * 48);
  CHECK(mapped <= std::size_t{n} * 48 + (std::size_t{4} << 20));
#endif

  // another thread frees half of them (its cache hands them back when full
  // and when it exits); then this thread allocates as many again
  std::thread other([&] {
    for (int i = 0; i < n; i += 2) Pool::deallocate(blocks[i]);
  });
  other.join();
  for (int i = 1; i < n; i += 2) REQUIRE(holds(blocks[i], static_cast<std::uint8_t>(i)));
  for (int i = 0; i < n; i += 2) {
    blocks[i] = Pool::allocate();
    fill(blocks[i], 0xAB);
  }
  for (int i = 1; i < n; i += 2) REQUIRE(holds(blocks[i], static_cast<std::uint8_t>(i)));
#ifndef SWARMEX_SLAB_POOL_OFF
  CHECK(Pool::mapped_bytes() == mapped);  // the freed blocks were reused, nothing new mapped
#endif
  for (void* p : blocks) Pool::deallocate(p);
}
