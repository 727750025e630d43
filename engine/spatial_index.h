#pragma once
// A uniform bucket grid over robot positions for neighbour queries
// (robot-ray hits, robot forces, sharing partners, collisions).

#include <cmath>
#include <cstdint>
#include <vector>

namespace swarmex {

class SpatialIndex {
 public:
  /// Rebuilds the index over n points; cell_m should be about the largest
  /// common query radius.
  void build(const double* x, const double* y, int n, double cell_m, double world_w_m,
             double world_h_m);

  /// Calls f(id) for every point in the buckets that overlap the square of
  /// half-side r around (x, y): a superset of the points within r.
  /// Order is by bucket, then id: callers that sum floats sort by id first.
  template <class F>
  void for_each_candidate(double x, double y, double r, F&& f) const {
    for_each_run(x, y, r, [&](int k0, int k1) {
      for (int k = k0; k < k1; ++k) f(ids_[k]);
    });
  }

  /// Ids of the points strictly within r of (x, y), excluding `self`, in id
  /// order, the points where they were at build().
  void within(double x, double y, double r, int self, std::vector<int>& out) const;

  /// Keeps, in order, the ids of `ids` strictly within r of (x, y), by the
  /// same test as within(): with px and py the positions given to build(),
  /// a list within() found for a radius of at least r becomes exactly the
  /// list it finds for r.
  static void keep_within(double x, double y, double r, const double* px, const double* py,
                          std::vector<int>& ids);

 private:
  // Calls run(k0, k1) for each row of the buckets that overlap the square of
  // half-side r around (x, y), bottom row first: the points [k0, k1) of
  // ids_ (buckets are stored row by row, so a row's are one run).
  template <class Run>
  void for_each_run(double x, double y, double r, Run&& run) const {
    const int bx0 = bucket(x - r, nx_), bx1 = bucket(x + r, nx_);
    const int by0 = bucket(y - r, ny_), by1 = bucket(y + r, ny_);
    for (int by = by0; by <= by1; ++by) run(start_[by * nx_ + bx0], start_[by * nx_ + bx1 + 1]);
  }
  // ascending, as std::sort would leave them (the ids are distinct)
  static void sort_ids(std::vector<int>& ids);
  [[nodiscard]] static bool near(double x, double y, double r2, double px, double py) {
    const double dx = px - x;
    const double dy = py - y;
    return dx * dx + dy * dy < r2;
  }
  [[nodiscard]] int bucket(double v, int n) const {
    const int b = static_cast<int>(std::floor(v * inv_cell_));
    return b < 0 ? 0 : (b >= n ? n - 1 : b);
  }

  double inv_cell_ = 1.0;
  int nx_ = 1;
  int ny_ = 1;
  std::vector<int> start_;  // (buckets + 1) offsets into ids_
  std::vector<int> ids_;    // (points) ids grouped by bucket, ascending within one
  std::vector<double> xs_, ys_;  // (points) their positions, in the same order: a query reads them in a run
  std::vector<int> bucket_of_;  // (points) scratch
};

}  // namespace swarmex
