#include "engine/spatial_index.h"

#include <catch2/catch.hpp>
#include <random>

using namespace swarmex;

namespace {

// the ids strictly within r of point `self`, others only, by brute force
std::vector<int> brute_within(const std::vector<double>& x, const std::vector<double>& y, int self, double r) {
  std::vector<int> out;
  for (int j = 0; j < static_cast<int>(x.size()); ++j) {
    const double dx = x[j] - x[self], dy = y[j] - y[self];
    if (j != self && dx * dx + dy * dy < r * r) out.push_back(j);
  }
  return out;
}

}  // namespace

TEST_CASE("neighbour queries equal brute force, and filtering a wider query equals a narrower one",
          "[spatial_index]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  std::vector<double> x, y;
  for (int k = 0; k < 1500; ++k) {
    x.push_back(u(rng));
    y.push_back(u(rng));
  }
  // points exactly 2 m and 3 m from point 0 along x: on the boundary, so out
  x.push_back(x[0] + 2.0);
  y.push_back(y[0]);
  x.push_back(x[0] + 3.0);
  y.push_back(y[0]);
  const int n = static_cast<int>(x.size());
  SpatialIndex index;
  index.build(x.data(), y.data(), n, 1.0, 20.0, 20.0);
  for (int self : {0, 1, 17, 600, 1499}) {
    std::vector<int> wide, narrow;
    index.within(x[self], y[self], 3.0, self, wide);
    CHECK(wide == brute_within(x, y, self, 3.0));
    for (double r : {3.0, 2.0, 0.5}) {
      index.within(x[self], y[self], r, self, narrow);
      CHECK(narrow == brute_within(x, y, self, r));
      std::vector<int> filtered = wide;
      SpatialIndex::keep_within(x[self], y[self], r, x.data(), y.data(), filtered);
      CHECK(filtered == narrow);
    }
  }
}

TEST_CASE("query results come in id order, however the ids of a crowd are spread", "[spatial_index]") {
  // 20,000 points: every 500th in a crowd around (10, 10), so a query there
  // finds 40 ids spread over the whole range; the rest far apart
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> near_centre(9.5, 10.5), far(30.0, 200.0);
  std::vector<double> x, y;
  for (int k = 0; k < 20000; ++k) {
    const bool crowd = k % 500 == 0;
    x.push_back(crowd ? near_centre(rng) : far(rng));
    y.push_back(crowd ? near_centre(rng) : far(rng));
  }
  // and a dense crowd of consecutive ids around (20, 20)
  for (int k = 0; k < 200; ++k) {
    x.push_back(19.0 + 0.1 * (k % 20));
    y.push_back(19.0 + 0.1 * (k / 20));
  }
  SpatialIndex index;
  index.build(x.data(), y.data(), static_cast<int>(x.size()), 1.0, 200.0, 200.0);
  for (int self : {0, 500, 20000, 20105}) {
    std::vector<int> got;
    index.within(x[self], y[self], 2.0, self, got);
    INFO("self " << self);
    CHECK(got.size() > 32);
    CHECK(got == brute_within(x, y, self, 2.0));
  }
}
