#include "engine/spatial_index.h"

#include <algorithm>

namespace swarmex {

void SpatialIndex::build(const double* x, const double* y, int n, double cell_m,
                         double world_w_m, double world_h_m) {
  inv_cell_ = 1.0 / cell_m;
  nx_ = std::max(1, static_cast<int>(std::ceil(world_w_m * inv_cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(world_h_m * inv_cell_)));
  start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  bucket_of_.resize(n);
  // counting sort: stable, so ids stay ascending inside a bucket
  for (int i = 0; i < n; ++i) {
    bucket_of_[i] = bucket(y[i], ny_) * nx_ + bucket(x[i], nx_);
    ++start_[bucket_of_[i] + 1];
  }
  for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  ids_.resize(n);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; ++i) ids_[fill[bucket_of_[i]]++] = i;
}

void SpatialIndex::within(double x, double y, double r, int self, const double* px,
                          const double* py, std::vector<int>& out) const {
  out.clear();
  const double r2 = r * r;
  for_each_candidate(x, y, r, [&](int j) {
    if (j != self && near(x, y, r2, px[j], py[j])) out.push_back(j);
  });
  std::sort(out.begin(), out.end());
}

void SpatialIndex::keep_within(double x, double y, double r, const double* px, const double* py,
                               std::vector<int>& ids) {
  const double r2 = r * r;
  std::erase_if(ids, [&](int j) { return !near(x, y, r2, px[j], py[j]); });
}

}  // namespace swarmex
