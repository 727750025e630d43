#pragma once
// The settle rule (model.md): a robot has settled when every position it
// took over the last window lies within a radius of where it was at the
// window's start. Positions are kept in a ring of window + 1 ticks.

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
    for (int i = 0; i < robots_; ++i) {
      x_[static_cast<std::size_t>(i) * ring_ + slot_] = x[i];
      y_[static_cast<std::size_t>(i) * ring_ + slot_] = y[i];
    }
    if (filled_ < ring_) ++filled_;
  }

  [[nodiscard]] double memory_bytes() const { return 16.0 * static_cast<double>(x_.size()); }

  /// Whether every robot has settled at the current tick (never before a
  /// whole window has been recorded).
  [[nodiscard]] bool all_settled(double radius) const {
    if (filled_ < ring_) return false;
    const int oldest = (slot_ + 1) % ring_;
    const double r2 = radius * radius;
    for (int i = 0; i < robots_; ++i) {
      const double* hx = &x_[static_cast<std::size_t>(i) * ring_];
      const double* hy = &y_[static_cast<std::size_t>(i) * ring_];
      // newest first: a moving robot fails at once
      for (int a = 0; a < ring_; ++a) {
        const int q = (slot_ - a + ring_) % ring_;
        const double dx = hx[q] - hx[oldest];
        const double dy = hy[q] - hy[oldest];
        if (dx * dx + dy * dy > r2) return false;
      }
    }
    return true;
  }

 private:
  int robots_;
  int ring_;
  std::vector<double> x_;  // (robots x window + 1) ring of positions
  std::vector<double> y_;
  int slot_ = -1;   // ring slot of the current tick
  int filled_ = 0;  // ticks recorded, up to window + 1
};

}  // namespace swarmex
