#pragma once
// The settle rule (model.md): a robot has settled when every position it
// took over the last window lies within a radius of where it was at the
// window's start. Positions are kept in a ring of window + 1 ticks, a
// tick's positions side by side (a tick writes a few cache lines, not one
// line a robot).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace swarmex {

class SettleTracker {
 public:
  SettleTracker(int robots, int window_ticks)
      : robots_(robots), ring_(window_ticks + 1),
        x_(static_cast<std::size_t>(robots) * ring_), y_(x_.size()) {}

  /// Positions at the current tick, by robot id.
  void record(const double* x, const double* y) {
    slot_ = (slot_ + 1) % ring_;
    std::copy(x, x + robots_, x_.begin() + static_cast<std::ptrdiff_t>(at(slot_, 0)));
    std::copy(y, y + robots_, y_.begin() + static_cast<std::ptrdiff_t>(at(slot_, 0)));
    if (filled_ < ring_) ++filled_;
  }

  [[nodiscard]] double memory_bytes() const { return 16.0 * static_cast<double>(x_.size()); }

  /// Whether every robot has settled at the current tick (never before a
  /// whole window has been recorded).
  [[nodiscard]] bool all_settled(double radius) const {
    if (filled_ < ring_) return false;
    const int oldest = (slot_ + 1) % ring_;
    const double r2 = radius * radius;
    // from the robot that failed last time, which most likely still moves
    // (a settled robot costs a whole window to check); the answer does
    // not depend on where the check starts
    for (int n = 0, i = unsettled_; n < robots_; ++n, i = i + 1 == robots_ ? 0 : i + 1) {
      const double ox = x_[at(oldest, i)], oy = y_[at(oldest, i)];
      // newest first: a moving robot fails at once
      for (int a = 0; a < ring_; ++a) {
        const std::size_t q = at((slot_ - a + ring_) % ring_, i);
        const double dx = x_[q] - ox;
        const double dy = y_[q] - oy;
        if (dx * dx + dy * dy > r2) {
          unsettled_ = i;
          return false;
        }
      }
    }
    return true;
  }

 private:
  // robot i's position at ring slot `slot`
  [[nodiscard]] std::size_t at(int slot, int i) const {
    return static_cast<std::size_t>(slot) * static_cast<std::size_t>(robots_) + static_cast<std::size_t>(i);
  }

  int robots_;
  int ring_;
  std::vector<double> x_;  // (window + 1 x robots) ring of positions
  std::vector<double> y_;
  int slot_ = -1;   // ring slot of the current tick
  int filled_ = 0;  // ticks recorded, up to window + 1
  mutable int unsettled_ = 0;  // the robot all_settled() found moving last
};

}  // namespace swarmex
