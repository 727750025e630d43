#include "engine/spatial_index.h"

#include <algorithm>
#include <bit>
#include <cstdint>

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
  xs_.resize(n);
  ys_.resize(n);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; ++i) {
    const int k = fill[bucket_of_[i]]++;
    ids_[k] = i;
    xs_[k] = x[i];
    ys_[k] = y[i];
  }
}

void SpatialIndex::within(double x, double y, double r, int self, std::vector<int>& out) const {
  out.clear();
  if (!(r >= 0)) return;  // (no point is within a negative radius)
  const double r2 = r * r;
  // each candidate is written and kept by its test, without a branch on it
  // (which half the candidates pass, in no pattern)
  std::size_t candidates = 0;
  for_each_run(x, y, r, [&](int k0, int k1) { candidates += static_cast<std::size_t>(k1 - k0); });
  out.resize(candidates);
  std::size_t kept = 0;
  for_each_run(x, y, r, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      out[kept] = ids_[k];
      kept += static_cast<std::size_t>((ids_[k] != self) & near(x, y, r2, xs_[k], ys_[k]));
    }
  });
  out.resize(kept);
  sort_ids(out);
}

void SpatialIndex::sort_ids(std::vector<int>& ids) {
  // many ids within a narrow range (a dense swarm): a bit a candidate id,
  // read back in order, instead of a comparison sort (ids are distinct)
  if (ids.size() > 32) {
    const auto [lo, hi] = std::minmax_element(ids.begin(), ids.end());
    const int base = *lo & ~63;
    const std::size_t words = static_cast<std::size_t>((*hi - base) / 64 + 1);
    if (words <= 2 * ids.size()) {
      thread_local std::vector<std::uint64_t> bits;
      bits.assign(words, 0);
      for (int id : ids) bits[static_cast<std::size_t>(id - base) / 64] |= std::uint64_t{1} << ((id - base) & 63);
      ids.clear();
      for (std::size_t w = 0; w < words; ++w) {
        for (std::uint64_t m = bits[w]; m != 0; m &= m - 1) {
          ids.push_back(base + static_cast<int>(64 * w) + std::countr_zero(m));
        }
      }
      return;
    }
  }
  std::sort(ids.begin(), ids.end());
}

void SpatialIndex::keep_within(double x, double y, double r, const double* px, const double* py,
                               std::vector<int>& ids) {
  const double r2 = r * r;
  std::size_t kept = 0;  // (without a branch on the test, as within())
  for (const int j : ids) {
    ids[kept] = j;
    kept += static_cast<std::size_t>(near(x, y, r2, px[j], py[j]));
  }
  ids.resize(kept);
}

}  // namespace swarmex
