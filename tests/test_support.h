#pragma once
// Small helpers several test files share.

#include <catch2/catch.hpp>

#include "engine/error.h"
#include "engine/grid.h"

namespace swarmex::test {

/// The InputError that f() raises; fails the test when it raises none.
template <class F>
InputError input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  FAIL("no InputError raised");
  throw;
}

/// Fraction of a grid's cells that are walls.
inline double wall_fraction(const OccupancyGrid& g) {
  double walls = 0;
  for (auto c : g.cells()) walls += c;
  return walls / static_cast<double>(g.cells().size());
}

}  // namespace swarmex::test
