#pragma once
// Counter-based random streams (Random123 Philox4x64-10). A draw is a pure
// function of (trial seed, robot, purpose, tick, index): it never depends on
// how many draws were made elsewhere, nor on the thread that makes it.

#include <Random123/philox.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace swarmex {

/// What a random draw is for; part of the stream key, so purposes never share
/// numbers. Values are fixed forever: changing one changes every trial.
enum class Purpose : std::uint64_t {
  start_pose = 1,
  control_jitter = 2,
  range_noise = 3,
  beam_dropout = 4,
  actuation_noise = 5,
  map_generator = 6,
  message_loss = 7,
  start_scatter = 8,
};

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t robot, Purpose purpose)
      : key_{{seed, (robot << 8) ^ static_cast<std::uint64_t>(purpose)}} {}

  /// Four independent 64-bit words for (tick, index).
  [[nodiscard]] r123::Philox4x64::ctr_type words(std::uint64_t tick, std::uint64_t index) const {
    r123::Philox4x64 rng;
    return rng({{tick, index, 0, 0}}, key_);
  }
  /// Uniform in [0, 1) from the top 53 bits of word k (0..3).
  [[nodiscard]] double uniform(std::uint64_t tick, std::uint64_t index, int k = 0) const {
    return to_unit(words(tick, index)[k]);
  }
  /// Standard normal by Box-Muller on words 0 and 1.
  [[nodiscard]] double normal(std::uint64_t tick, std::uint64_t index) const {
    const auto w = words(tick, index);
    const double u1 = 1.0 - to_unit(w[0]);  // (0, 1]
    const double u2 = to_unit(w[1]);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  /// Uniform integer in [lo, hi].
  [[nodiscard]] std::int64_t integer(std::uint64_t tick, std::uint64_t index, std::int64_t lo,
                                     std::int64_t hi) const {
    const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<std::int64_t>(words(tick, index)[0] % span);
  }

  static double to_unit(std::uint64_t w) { return static_cast<double>(w >> 11) * 0x1.0p-53; }

 private:
  r123::Philox4x64::key_type key_;
};

}  // namespace swarmex
