#pragma once
// Small descriptive statistics for study summaries.

#include <cmath>
#include <cstddef>
#include <vector>

namespace swarmex::stats {

/// Two-sided 95% quantile of Student's t with `df` degrees of freedom
/// (exact table to 30, then the Cornish-Fisher expansion about the normal).
[[nodiscard]] inline double t975(std::size_t df) {
  static const double table[31] = {0,      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                                   2.306,  2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
                                   2.120,  2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
                                   2.064,  2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df == 0) return NAN;
  if (df <= 30) return table[df];
  const double z = 1.959963984540054, n = static_cast<double>(df);
  return z + (z * z * z + z) / (4 * n) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * n * n);
}

/// Mean and 95% confidence half-width of the finite values of `v`.
struct MeanCI {
  double mean = NAN;
  double half_width = NAN;
  std::size_t n = 0;
};

[[nodiscard]] inline MeanCI mean_ci(const std::vector<double>& v) {
  MeanCI r;
  double sum = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++r.n;
    }
  }
  if (r.n == 0) return r;
  r.mean = sum / static_cast<double>(r.n);
  if (r.n < 2) return r;
  double ss = 0;
  for (double x : v) {
    if (std::isfinite(x)) ss += (x - r.mean) * (x - r.mean);
  }
  const double sd = std::sqrt(ss / static_cast<double>(r.n - 1));
  r.half_width = t975(r.n - 1) * sd / std::sqrt(static_cast<double>(r.n));
  return r;
}

}  // namespace swarmex::stats
