"""Tests of tools/swarmex_stats.py against values worked out by hand.

    /usr/bin/python3 -m unittest discover -s tests/tools -v
"""

import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import swarmex_stats as S  # noqa: E402

T_975_4 = 2.7764451051977987  # Student t, 97.5 % quantile, 4 degrees of freedom (tables: 2.776)


class MeanCI(unittest.TestCase):
    def test_one_to_five(self):
        # mean 3, s^2 = (4+1+0+1+4)/4 = 2.5, half-width t(4) * sqrt(2.5) / sqrt(5)
        r = S.mean_ci([1, 2, 3, 4, 5])
        self.assertEqual(r.n, 5)
        self.assertAlmostEqual(r.mean, 3.0, places=12)
        h = T_975_4 * math.sqrt(2.5) / math.sqrt(5)
        self.assertAlmostEqual(r.hi - r.mean, h, places=9)
        self.assertAlmostEqual(r.mean - r.lo, h, places=9)
        self.assertAlmostEqual(h, 2.776 * math.sqrt(2.5) / math.sqrt(5), delta=1e-3)  # the table value

    def test_nan_ignored(self):
        r = S.mean_ci([1, float("nan"), 2, 3, 4, 5, float("nan")])
        self.assertEqual(r.n, 5)
        self.assertAlmostEqual(r.mean, 3.0)
        self.assertAlmostEqual(r.hi, S.mean_ci([1, 2, 3, 4, 5]).hi)

    def test_two_values(self):
        # mean 3, s = sqrt(2), t(1) = 12.706: half-width 12.706 * sqrt(2) / sqrt(2) = 12.706
        r = S.mean_ci([2, 4])
        self.assertAlmostEqual(r.hi - 3.0, 12.7062047, places=5)

    def test_90_percent(self):
        # t(4) at 95 % (two-sided 90 %) = 2.132
        r = S.mean_ci([1, 2, 3, 4, 5], level=0.90)
        self.assertAlmostEqual(r.hi - 3.0, 2.131847 * math.sqrt(0.5), places=5)

    def test_degenerate(self):
        r = S.mean_ci([7.0])
        self.assertEqual((r.mean, r.n), (7.0, 1))
        self.assertTrue(math.isnan(r.lo) and math.isnan(r.hi))
        r = S.mean_ci([])
        self.assertEqual(r.n, 0)
        self.assertTrue(math.isnan(r.mean))
        r = S.mean_ci([float("nan")] * 3)
        self.assertEqual(r.n, 0)
        r = S.mean_ci([5, 5, 5])
        self.assertEqual((r.mean, r.lo, r.hi), (5.0, 5.0, 5.0))

    def test_columns_match_scalar(self):
        x = np.array([[1, 10], [2, 10], [3, 13], [4, 10], [5, 12]], dtype=float)
        m, lo, hi = S.mean_ci_columns(x)
        for j in range(2):
            r = S.mean_ci(x[:, j])
            self.assertAlmostEqual(m[j], r.mean)
            self.assertAlmostEqual(lo[j], r.lo)
            self.assertAlmostEqual(hi[j], r.hi)


class MannWhitneyU(unittest.TestCase):
    def test_u_with_ties(self):
        # a=[1,2,3] b=[2,2,2]: 3 pairs a>b (3 vs each 2), 3 tied pairs (2 vs each 2): U = 3 + 3/2
        self.assertEqual(S.u_statistic([1, 2, 3], [2, 2, 2]), 4.5)
        # a=[3,5,7] b=[1,5,6]: a>b pairs 3>1, 5>1, 7>1, 7>5, 7>6 = 5; one tie 5=5: U = 5.5
        self.assertEqual(S.u_statistic([3, 5, 7], [1, 5, 6]), 5.5)
        self.assertEqual(S.u_statistic([1, 5, 6], [3, 5, 7]), 3.5)  # n_a n_b - U

    def test_u_separated(self):
        self.assertEqual(S.u_statistic([1, 2, 3, 4], [5, 6, 7, 8, 9]), 0.0)
        self.assertEqual(S.u_statistic([5, 6, 7, 8, 9], [1, 2, 3, 4]), 20.0)

    def test_u_matches_brute_force(self):
        rng = np.random.default_rng(3)
        a = rng.integers(0, 6, 40).astype(float)
        b = rng.integers(0, 6, 31).astype(float)
        brute = sum((x > y) + 0.5 * (x == y) for x in a for y in b)
        self.assertEqual(S.u_statistic(a, b), brute)
        self.assertEqual(S.mann_whitney(a, b).u, brute)

    def test_exact_p_small_samples(self):
        # completely separated 4 vs 5: of the C(9,4) = 126 equally likely splits,
        # U = 0 and U = 20 are the two as extreme: p = 2/126
        r = S.mann_whitney([1, 2, 3, 4], [5, 6, 7, 8, 9])
        self.assertEqual(r.u, 0.0)
        self.assertAlmostEqual(r.p, 2 / 126, places=12)

    def test_permutation_p_one_trial_against_ties(self):
        # one value below 200 identical ones: of the 201 places the single trial can
        # take, only one (the lowest) gives |U - 100| >= 100: p = 1/201, not the
        # normal approximation's ~1e-45
        r = S.mann_whitney([0.99], [1.0] * 200)
        self.assertEqual(r.u, 0.0)
        self.assertAlmostEqual(r.p, 1 / 201, places=12)
        self.assertEqual(S.mann_whitney_method(1, 200), "permutation-exact")
        self.assertEqual(S.mann_whitney_method(10, 200), "scipy-auto")

    def test_permutation_p_with_ties_by_enumeration(self):
        from itertools import combinations
        a, b = [1, 2, 2, 3], [2, 3, 3, 4, 4]
        pooled = a + b
        u0 = S.u_statistic(a, b)
        mu = len(a) * len(b) / 2
        hits = tot = 0
        for idx in combinations(range(len(pooled)), len(a)):
            x = [pooled[i] for i in idx]
            y = [pooled[i] for i in range(len(pooled)) if i not in idx]
            hits += abs(S.u_statistic(x, y) - mu) >= abs(u0 - mu) - 1e-12
            tot += 1
        self.assertAlmostEqual(S.mann_whitney(a, b).p, hits / tot, places=12)

    def test_large_samples_use_scipy(self):
        from scipy.stats import mannwhitneyu
        rng = np.random.default_rng(5)
        a, b = rng.normal(0, 1, 60), rng.normal(0.5, 1, 50)
        r = S.mann_whitney(a, b)
        ref = mannwhitneyu(a, b, alternative="two-sided", method="auto")
        self.assertAlmostEqual(r.u, ref.statistic)
        self.assertAlmostEqual(r.p, ref.pvalue)

    def test_identical_and_empty(self):
        self.assertEqual(S.mann_whitney([2, 2, 2], [2, 2]).p, 1.0)
        r = S.mann_whitney([], [1, 2])
        self.assertTrue(math.isnan(r.u) and math.isnan(r.p))

    def test_infinity_is_worst(self):
        # censored "never reached" (+inf) ranks above every finite time
        a = S.censor_never_reached([float("nan"), float("nan"), 500.0])
        self.assertTrue(np.isinf(a[:2]).all())
        self.assertEqual(S.u_statistic(a, [10.0, 20.0, 600.0]), 2 * 3 + 2)  # inf > all; 500 > 10, 20
        r = S.mann_whitney(np.r_[a, [np.inf] * 20], np.r_[[10.0] * 20])
        self.assertLess(r.p, 0.01)


class Holm(unittest.TestCase):
    def test_known_vector(self):
        # sorted 0.005 0.01 0.03 0.04 times 4 3 2 1 = 0.02 0.03 0.06 0.04 -> running max 0.02 0.03 0.06 0.06
        got = S.holm([0.01, 0.04, 0.03, 0.005])
        for g, want in zip(got, [0.03, 0.06, 0.06, 0.02]):
            self.assertAlmostEqual(g, want, places=12)

    def test_capped_and_monotone(self):
        self.assertEqual(S.holm([0.5, 0.6]), [1.0, 1.0])
        p = [0.2, 0.001, 0.04, 0.04, 0.9]
        adj = S.holm(p)
        order = np.argsort(p, kind="stable")
        self.assertTrue(all(np.diff(np.array(adj)[order]) >= 0))
        self.assertTrue(all(x >= y for x, y in zip(adj, p)))

    def test_nan_not_in_family(self):
        got = S.holm([0.01, float("nan"), 0.02])
        self.assertAlmostEqual(got[0], 0.02)
        self.assertTrue(math.isnan(got[1]))
        self.assertAlmostEqual(got[2], 0.02)
        self.assertEqual(S.holm([]), [])

    def test_tiny_p_values_survive(self):
        self.assertAlmostEqual(S.holm([1e-67, 0.5])[0] / 2e-67, 1.0)


class Cliff(unittest.TestCase):
    def test_known(self):
        d = S.cliffs_delta([1, 2, 3], [2, 2, 2])   # 3 greater, 3 less
        self.assertEqual(d.delta, 0.0)
        self.assertEqual(d.magnitude, "negligible")
        d = S.cliffs_delta([2, 3, 4], [1, 2, 3])   # 6 greater, 1 less, 2 ties: 5/9
        self.assertAlmostEqual(d.delta, 5 / 9)
        self.assertEqual(d.magnitude, "large")
        self.assertEqual(S.cliffs_delta([1, 2], [3, 4]).delta, -1.0)
        # a=[1,2,3,4,5] b=[3]: 2 greater, 2 less -> 0; b=[2]: 3 greater, 1 less -> 2/5
        self.assertEqual(S.cliffs_delta([1, 2, 3, 4, 5], [3]).delta, 0.0)
        self.assertAlmostEqual(S.cliffs_delta([1, 2, 3, 4, 5], [2]).delta, 0.4)

    def test_magnitudes(self):
        self.assertEqual(S.cliffs_magnitude(0.146), "negligible")
        self.assertEqual(S.cliffs_magnitude(-0.147), "small")
        self.assertEqual(S.cliffs_magnitude(0.329), "small")
        self.assertEqual(S.cliffs_magnitude(0.33), "medium")
        self.assertEqual(S.cliffs_magnitude(-0.474), "large")

    def test_relation_to_u(self):
        # delta = 2U/(n_a n_b) - 1
        a, b = [3, 5, 7, 7], [1, 5, 6]
        self.assertAlmostEqual(S.cliffs_delta(a, b).delta, 2 * S.u_statistic(a, b) / 12 - 1)


class Bootstrap(unittest.TestCase):
    a = 10.0 + np.linspace(-1, 1, 50)
    b = np.linspace(-1, 1, 50)

    def test_contains_true_difference(self):
        diff, lo, hi = S.bootstrap_diff_ci(self.a, self.b, n_boot=4000, seed=1)
        self.assertAlmostEqual(diff, 10.0)
        self.assertTrue(lo < 10.0 < hi)
        self.assertGreater(lo, 0.0)
        # close to the normal interval: sd of linspace(-1,1,50) is ~0.583
        half = 1.96 * math.sqrt(2 * self.b.var() / 50)
        self.assertAlmostEqual((hi - lo) / 2, half, delta=0.2 * half)

    def test_reproducible(self):
        r1 = S.bootstrap_diff_ci(self.a, self.b, n_boot=3000, seed=42)
        r2 = S.bootstrap_diff_ci(self.a, self.b, n_boot=3000, seed=42)
        r3 = S.bootstrap_diff_ci(self.a, self.b, n_boot=3000, seed=43)
        self.assertEqual(r1, r2)
        self.assertNotEqual(r1[1:], r3[1:])
        self.assertEqual(S.bootstrap_diff_ci(self.a, self.b, n_boot=500, seed=[7, 1, 2]),
                         S.bootstrap_diff_ci(self.a, self.b, n_boot=500, seed=[7, 1, 2]))

    def test_difference_is_of_the_means(self):
        x = np.arange(30.0)
        r = S.bootstrap_diff_ci(x, x[::-1] + 1, n_boot=100, seed=9)
        self.assertAlmostEqual(r[0], -1.0)

    def test_nan_and_empty(self):
        d, lo, hi = S.bootstrap_diff_ci([1, 2, float("nan"), 3], [1, 2, 3], n_boot=200)
        self.assertAlmostEqual(d, 0.0)
        self.assertTrue(all(math.isnan(v) for v in S.bootstrap_diff_ci([], [1.0])))

    def test_constant_samples(self):
        self.assertEqual(S.bootstrap_diff_ci([3, 3, 3], [1, 1], n_boot=100), (2.0, 2.0, 2.0))


class ScalingExponent(unittest.TestCase):
    small = 1.0 + 0.1 * np.linspace(-1, 1, 40)   # mean 1 at size 10

    def test_exponent_of_the_means(self):
        # a mean 4 times larger at 100 times the size: k = log 4 / log 100
        k, lo, hi = S.scaling_exponent_ci(4 * self.small, self.small, 1000, 10, n_boot=2000, seed=3)
        self.assertAlmostEqual(k, math.log(4) / math.log(100))
        self.assertTrue(lo < k < hi)
        # proportional growth is 1, no growth 0, a fall below 0
        self.assertAlmostEqual(S.scaling_exponent_ci(10 * self.small, self.small, 100, 10, n_boot=10)[0], 1.0)
        self.assertAlmostEqual(S.scaling_exponent_ci(self.small, self.small, 100, 10, n_boot=10)[0], 0.0)
        self.assertLess(S.scaling_exponent_ci(0.5 * self.small, self.small, 100, 10, n_boot=10)[0], 0.0)

    def test_interval_from_the_same_draws_as_the_difference(self):
        # one generator and one order of draws: the replicates' means agree
        a, b = 3 + np.sin(np.arange(25.0)), 2 + np.cos(np.arange(31.0))
        k, lo, hi = S.scaling_exponent_ci(a, b, 20, 10, n_boot=4000, seed=[5, 1])
        ma, mb = S._bootstrap_means(a, b, 4000, [5, 1])
        q = [50.0 * (1 - 0.95), 50.0 * (1 + 0.95)]
        want = np.percentile(np.log(ma / mb) / math.log(2), q)
        self.assertEqual((lo, hi), (float(want[0]), float(want[1])))
        d = S.bootstrap_diff_ci(a, b, n_boot=4000, seed=[5, 1])
        self.assertEqual(d[1:], tuple(float(v) for v in np.percentile(ma - mb, q)))

    def test_difference_draws_as_before_the_shared_helper(self):
        # values of bootstrap_diff_ci from before it shared its draws with
        # scaling_exponent_ci (eb6a595^): one chunk, and many chunks
        r = np.random.default_rng(1)
        a, b = r.normal(1, 1, 37), r.normal(0, 2, 23)
        self.assertEqual(S.bootstrap_diff_ci(a, b, n_boot=5000, seed=[3, 1, 2]),
                         (1.4240627219376871, 0.7631380761756806, 2.092228117510755))
        big = r.normal(0, 1, 300000)
        self.assertEqual(S.bootstrap_diff_ci(big, b, n_boot=50, seed=5),
                         (0.3809467428877781, -0.10560012632072603, 0.817558818261162))

    def test_not_estimable(self):
        nan3 = lambda r: all(math.isnan(v) for v in r)  # noqa: E731
        self.assertTrue(nan3(S.scaling_exponent_ci([], [1.0], 10, 1)))
        self.assertTrue(nan3(S.scaling_exponent_ci([1.0], [1.0], 10, 10)))
        self.assertTrue(nan3(S.scaling_exponent_ci([-1.0, 0.5], [1.0], 10, 1)))
        # one trial: a value, no interval
        k, lo, hi = S.scaling_exponent_ci([2.0], [1.0, 1.0], 10, 1)
        self.assertAlmostEqual(k, math.log(2) / math.log(10))
        self.assertTrue(math.isnan(lo) and math.isnan(hi))
        # a positive mean whose replicates can fall to zero or below: no interval
        k, lo, hi = S.scaling_exponent_ci([-1.0, 3.0], [1.0, 2.0], 10, 1, n_boot=200)
        self.assertAlmostEqual(k, math.log(1.0 / 1.5) / math.log(10))
        self.assertTrue(math.isnan(lo) and math.isnan(hi))


class RequiredN(unittest.TestCase):
    def test_smaller_effects_need_more(self):
        b = np.linspace(0, 1, 40)
        sizes = [S.required_n(b + d, b).exclude_zero for d in (0.5, 0.2, 0.1, 0.05)]
        self.assertEqual(sizes, sorted(sizes))
        self.assertLess(sizes[0], sizes[-1])

    def test_is_the_least_n(self):
        from scipy.stats import t
        a, b = np.linspace(0.4, 0.6, 20), np.linspace(0.35, 0.65, 30)
        a = a + 0.03
        r = S.required_n(a, b, half_width=0.01)
        va, vb = a.var(ddof=1), b.var(ddof=1)
        diff = abs(a.mean() - b.mean())

        def half(n):
            df = (n - 1) * (va + vb) ** 2 / (va ** 2 + vb ** 2)
            return t.ppf(0.975, df) * math.sqrt((va + vb) / n)

        for n, bound in ((r.exclude_zero, diff), (r.half_width, 0.01)):
            self.assertLess(half(n), bound)
            self.assertGreaterEqual(half(n - 1), bound)

    def test_hand_value(self):
        # s_a = s_b = 1, diff 1: least n with t(df) * sqrt(2/n) < 1, Welch df = 2(n-1).
        # The normal answer would be 2 * 1.96^2 = 7.7; with t: n=8: t(14)=2.145 * 0.5 = 1.072 (no),
        # n=9: t(16)=2.120 * 0.4714 = 0.9993 (yes) -> 9
        a = np.array([-1.0, 1.0]) * math.sqrt(0.5) + 1.0  # mean 1, var 1
        b = np.array([-1.0, 1.0]) * math.sqrt(0.5)        # mean 0, var 1
        r = S.required_n(a, b)
        from scipy.stats import t
        self.assertLess(t.ppf(0.975, 2 * (r.exclude_zero - 1)) * math.sqrt(2 / r.exclude_zero), 1.0)
        self.assertGreaterEqual(t.ppf(0.975, 2 * (r.exclude_zero - 2)) * math.sqrt(2 / (r.exclude_zero - 1)), 1.0)
        self.assertEqual(r.exclude_zero, 9)

    def test_not_estimable(self):
        self.assertIsNone(S.required_n([1, 2, 3], [1, 2, 3]).exclude_zero)   # no difference
        self.assertEqual(S.required_n([1, 2], [1]), (None, None))             # too few values
        self.assertEqual(S.required_n([5, 5], [1, 1]), (2, 2))               # no spread at all


if __name__ == "__main__":
    unittest.main()
