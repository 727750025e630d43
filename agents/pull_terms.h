#pragma once
// The inverse-square terms of a batch of points, the frontier and robot
// forces' inner loop (controllers.cpp). It is built twice from one body:
// for AVX2 (four terms at a time) and for the x86-64 baseline. The force
// sums call the AVX2 build where the processor has AVX2. Both must give the
// same bits, so that a trial's digest does not depend on the machine;
// tests/agents/controllers_test.cpp compares them where both can run.

#include <cstddef>

namespace swarmex::agents::detail {

/// tx[j], ty[j]: the term of point (cx[j], cy[j]) seen from (x, y), for
/// j < m (add_inverse_square's, +0.0 for a point at (x, y)).
void pull_terms_baseline(double x, double y, const double* cx, const double* cy, std::size_t m, double q,
                         double radius, double* tx, double* ty);
/// The same, built for AVX2: call it only where have_avx2().
void pull_terms_avx2(double x, double y, const double* cx, const double* cy, std::size_t m, double q,
                     double radius, double* tx, double* ty);
[[nodiscard]] bool have_avx2();

}  // namespace swarmex::agents::detail
