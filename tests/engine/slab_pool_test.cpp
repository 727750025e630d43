#include "engine/slab_pool.h"

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

using namespace swarmex;

namespace {

void fill(void* p, std::uint8_t v) { std::memset(p, v, 48); }
bool holds(const void* p, std::uint8_t v) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  for (int i = 0; i < 48; ++i)
    if (b[i] != v) return false;
  return true;
}

}  // namespace

TEST_CASE("slab pool blocks are distinct, aligned, and come back when their thread exits",
          "[slab_pool]") {
  using Pool = SlabPool<48>;  // a pool of its own, so other tests' tiles do not count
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
  const std::size_t pooled = Pool::pooled_blocks();
#endif

  // another thread frees half of them: the batches it hands on while it
  // runs and the rest of its list when it exits all reach the shared pool
  std::thread other([&] {
    for (int i = 0; i < n; i += 2) Pool::deallocate(blocks[i]);
  });
  other.join();
#ifndef SWARMEX_SLAB_POOL_OFF
  CHECK(Pool::pooled_blocks() == pooled + n / 2);
#endif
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

TEST_CASE("slab pool blocks stay distinct while threads allocate and free each other's at once",
          "[slab_pool]") {
  using Pool = SlabPool<64>;
  constexpr int threads = 4, rounds = 20, per_round = 3000;
  // each thread frees, each round, the blocks its neighbour made the round
  // before, while every thread allocates and fills new ones
  std::vector<std::vector<std::vector<void*>>> made(
      rounds, std::vector<std::vector<void*>>(threads));
  std::vector<int> bad(threads, 0);
  auto work = [&](int t, int round) {
    auto& mine = made[round][t];
    for (int k = 0; k < per_round; ++k) {
      mine.push_back(Pool::allocate());
      std::memset(mine.back(), t * 16 + round % 16, 64);
    }
    if (round > 0) {
      for (void* p : made[round - 1][(t + 1) % threads]) {
        const auto* b = static_cast<const std::uint8_t*>(p);
        const int want = ((t + 1) % threads) * 16 + (round - 1) % 16;
        for (int i = 0; i < 64; ++i) bad[t] += b[i] != want;  // a block handed out twice
        Pool::deallocate(p);
      }
    }
  };
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, t, round);
    for (auto& th : pool) th.join();
  }
  for (int t = 0; t < threads; ++t) CHECK(bad[t] == 0);
  for (auto& p : made[rounds - 1])
    for (void* b : p) Pool::deallocate(b);
}
