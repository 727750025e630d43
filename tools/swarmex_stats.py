"""Statistics for swarmex study reports.

Pure, deterministic functions on one-dimensional samples (lists or numpy
arrays of floats); no plotting and no file access. NaN values are dropped
by every function here ("ignore NaN"): a caller that wants another policy
for missing values (for example "never reached 90 % coverage" counted as
worse than any reached time) applies it before calling, see
``censor_never_reached``.

Conventions
-----------
* ``level`` is the two-sided confidence level (0.95 = 95 %).
* Differences are always ``mean(a) - mean(b)``.
* Functions return ``nan`` (or ``None`` for counts) where a quantity is
  not estimable (too few values), never raise on empty input.

Used with /usr/bin/python3 (Debian) with numpy and scipy.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Optional, Sequence

import numpy as np
from scipy import stats as _st

#: default seed of the bootstrap generator (numpy PCG64)
BOOTSTRAP_SEED = 20150604

#: Cliff's delta magnitude thresholds (Romano et al. 2006)
CLIFF_THRESHOLDS = ((0.147, "negligible"), (0.33, "small"), (0.474, "medium"))


class MeanCI(NamedTuple):
    """A mean with its Student-t confidence interval over ``n`` values."""

    mean: float
    lo: float
    hi: float
    n: int


class MannWhitney(NamedTuple):
    """Mann-Whitney U of the first sample and the two-sided p-value."""

    u: float
    p: float


class CliffsDelta(NamedTuple):
    """Cliff's delta in [-1, 1] and its conventional magnitude label."""

    delta: float
    magnitude: str


class RequiredN(NamedTuple):
    """Trials per group needed (see :func:`required_n`); ``None`` = not estimable/never."""

    exclude_zero: Optional[int]
    half_width: Optional[int]


def _clean(x) -> np.ndarray:
    """Float array of ``x`` with NaN removed (infinities are kept)."""
    a = np.asarray(x, dtype=float).ravel()
    return a[~np.isnan(a)]


def mean_ci(x: Sequence[float], level: float = 0.95) -> MeanCI:
    """Mean and Student-t confidence interval of ``x``, NaN ignored.

    The interval is ``mean +- t_{n-1, (1+level)/2} * s / sqrt(n)`` with ``s``
    the sample standard deviation (ddof=1). With one value the interval is
    (nan, nan); with none everything is nan and ``n`` is 0.

    >>> r = mean_ci([1, 2, 3, 4, 5])
    >>> round(r.mean, 3), round(r.hi - r.mean, 3), r.n
    (3.0, 1.963, 5)
    """
    a = _clean(x)
    n = int(a.size)
    if n == 0:
        return MeanCI(math.nan, math.nan, math.nan, 0)
    m = float(a.mean())
    if n == 1:
        return MeanCI(m, math.nan, math.nan, 1)
    s = float(a.std(ddof=1))
    h = float(_st.t.ppf(0.5 + level / 2.0, n - 1)) * s / math.sqrt(n)
    return MeanCI(m, m - h, m + h, n)


def mean_ci_columns(x: np.ndarray, level: float = 0.95):
    """Column-wise :func:`mean_ci` of a 2-d array [samples, columns] without NaN.

    Returns (mean, lo, hi) arrays; lo/hi are nan when there are fewer than
    two rows. Used for coverage curves (trials x seconds).
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    if n == 0:
        nan = np.full(x.shape[1:], math.nan)
        return nan, nan, nan
    m = x.mean(axis=0)
    if n == 1:
        nan = np.full_like(m, math.nan)
        return m, nan, nan
    h = float(_st.t.ppf(0.5 + level / 2.0, n - 1)) * x.std(axis=0, ddof=1) / math.sqrt(n)
    return m, m - h, m + h


def _bootstrap_means(x: np.ndarray, y: np.ndarray, n_boot: int, seed):
    """``n_boot`` replicate means of ``x`` and of ``y``, each resampled with
    replacement at its own size, from ``numpy.random.Generator(PCG64(seed))``
    (the draws of ``x`` before those of ``y`` in each chunk of replicates)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    ma = np.empty(n_boot, dtype=float)
    mb = np.empty(n_boot, dtype=float)
    # chunks of at most ~4M drawn indices keep the memory small for big samples
    chunk = max(1, int(4_000_000 // (x.size + y.size)))
    for s in range(0, n_boot, chunk):
        k = min(chunk, n_boot - s)
        ma[s:s + k] = x[rng.integers(0, x.size, size=(k, x.size))].mean(axis=1)
        mb[s:s + k] = y[rng.integers(0, y.size, size=(k, y.size))].mean(axis=1)
    return ma, mb


def _percentiles(reps: np.ndarray, level: float):
    lo, hi = np.percentile(reps, [50.0 * (1.0 - level), 50.0 * (1.0 + level)])
    return float(lo), float(hi)


def bootstrap_diff_ci(a, b, n_boot: int = 10000, level: float = 0.95, seed=BOOTSTRAP_SEED):
    """Percentile bootstrap CI of ``mean(a) - mean(b)``, NaN ignored.

    Each of ``n_boot`` replicates resamples ``a`` and ``b`` independently
    with replacement (same sizes) and takes the difference of the means;
    the interval is the ``(1-level)/2`` and ``(1+level)/2`` percentiles
    (numpy's linear interpolation) of the replicates. The generator is
    ``numpy.random.Generator(PCG64(seed))``: ``seed`` may be an int or a
    sequence of ints, and the same inputs and seed give the same interval.

    Returns ``(diff, lo, hi)``; all nan if either sample is empty.
    """
    x, y = _clean(a), _clean(b)
    if x.size == 0 or y.size == 0:
        return (math.nan, math.nan, math.nan)
    ma, mb = _bootstrap_means(x, y, n_boot, seed)
    return (float(x.mean() - y.mean()),) + _percentiles(ma - mb, level)


def scaling_exponent_ci(a, b, n_a: float, n_b: float, n_boot: int = 10000, level: float = 0.95,
                        seed=BOOTSTRAP_SEED):
    """The exponent k of ``mean ~ n**k`` between two sizes: ``log(mean(a) /
    mean(b)) / log(n_a / n_b)``, with a percentile bootstrap CI drawn as in
    bootstrap_diff_ci (NaN ignored). 1: the mean grows in proportion to n;
    0: it does not change; below 0: it falls.

    Returns ``(k, lo, hi)``; all nan if a sample is empty, n_a equals n_b,
    or a mean is not positive; the interval nan if a sample holds one value
    (its resamples would not vary) or a replicate's mean is not positive.
    """
    x, y = _clean(a), _clean(b)
    if x.size == 0 or y.size == 0 or n_a <= 0 or n_b <= 0 or n_a == n_b or x.mean() <= 0 or y.mean() <= 0:
        return (math.nan, math.nan, math.nan)
    span = math.log(n_a / n_b)
    k = float(math.log(x.mean() / y.mean()) / span)
    if x.size < 2 or y.size < 2:
        return (k, math.nan, math.nan)
    ma, mb = _bootstrap_means(x, y, n_boot, seed)
    if (ma <= 0).any() or (mb <= 0).any():
        return (k, math.nan, math.nan)
    return (k,) + _percentiles(np.log(ma / mb) / span, level)


def _pair_counts(a: np.ndarray, b: np.ndarray):
    """(#pairs a>b, #pairs a<b, #ties) over all pairs, by sorting (O(n log n))."""
    bs = np.sort(b)
    below = np.searchsorted(bs, a, side="left")   # b < a
    not_above = np.searchsorted(bs, a, side="right")  # b <= a
    gt = int(below.sum())
    ties = int((not_above - below).sum())
    lt = int(a.size * b.size - gt - ties)
    return gt, lt, ties


def u_statistic(a, b) -> float:
    """Mann-Whitney U of ``a``: #pairs (a_i > b_j) plus half the tied pairs. NaN dropped."""
    x, y = _clean(a), _clean(b)
    gt, _, ties = _pair_counts(x, y)
    return gt + 0.5 * ties


#: below this many values in the smaller sample the p-value is a permutation test
SMALL_SAMPLE = 10
#: exact enumeration of the permutation distribution up to this many splits
EXACT_SPLITS = 200_000
#: Monte Carlo resamples (fixed seed) beyond that
PERMUTATIONS = 20_000


def mann_whitney_method(n_a: int, n_b: int) -> str:
    """Which p-value :func:`mann_whitney` uses for sample sizes ``n_a``, ``n_b``.

    'scipy-auto' (scipy.stats.mannwhitneyu, method='auto': exact for samples of
    at most 8 without ties, else the normal approximation with tie and
    continuity correction), 'permutation-exact' or 'permutation-monte-carlo'
    (the smaller sample has fewer than SMALL_SAMPLE values: the normal
    approximation is unreliable there, badly so with many ties, for example
    one trial against 200 identical values).
    """
    k, n = min(n_a, n_b), n_a + n_b
    if k == 0:
        return "none"
    if k >= SMALL_SAMPLE:
        return "scipy-auto"
    return "permutation-exact" if math.comb(n, k) <= EXACT_SPLITS else "permutation-monte-carlo"


def _permutation_p(x: np.ndarray, y: np.ndarray, u: float) -> float:
    """Two-sided permutation p-value of U of ``x`` (midranks, so ties are exact)."""
    pooled = np.concatenate([x, y])
    ranks = _st.rankdata(pooled)              # midranks
    n, nx = pooled.size, x.size
    small_is_x = nx <= n - nx
    k = nx if small_is_x else n - nx
    mu = nx * (n - nx) / 2.0
    dev = abs(u - mu) - 1e-9 * max(1.0, mu)
    if math.comb(n, k) <= EXACT_SPLITS:
        from itertools import combinations
        idx = np.fromiter((i for c in combinations(range(n), k) for i in c), dtype=np.int64).reshape(-1, k)
    else:
        rng = np.random.Generator(np.random.PCG64(BOOTSTRAP_SEED))
        idx = np.argpartition(rng.random((PERMUTATIONS, n)), k - 1, axis=1)[:, :k]
    rs = ranks[idx].sum(axis=1)
    u_small = rs - k * (k + 1) / 2.0          # U of the small sample in each split
    u_x = u_small if small_is_x else nx * (n - nx) - u_small
    hits = int(np.count_nonzero(np.abs(u_x - mu) >= dev))
    if idx.shape[0] == PERMUTATIONS and math.comb(n, k) > EXACT_SPLITS:
        return min(1.0, (hits + 1) / (PERMUTATIONS + 1))
    return min(1.0, hits / idx.shape[0])


def mann_whitney(a, b) -> MannWhitney:
    """Two-sided Mann-Whitney U test of ``a`` against ``b``, NaN dropped.

    U is computed here by counting pairs (``u_statistic``) and checked
    against ``scipy.stats.mannwhitneyu(a, b, method='auto')``, which gives
    the p-value (exact for samples of at most 8 without ties, otherwise the
    normal approximation with tie and continuity correction). When the
    smaller sample has fewer than ``SMALL_SAMPLE`` (10) values the p-value is
    instead a permutation test of U on the midranks (exact enumeration when
    there are at most 200 000 splits, else 20 000 random splits with a fixed
    seed), see :func:`mann_whitney_method`. When every value of both samples
    is the same the p-value is 1. Infinite values are allowed (they rank
    above every finite value). Returns (nan, nan) when a sample is empty.
    """
    x, y = _clean(a), _clean(b)
    if x.size == 0 or y.size == 0:
        return MannWhitney(math.nan, math.nan)
    u = u_statistic(x, y)
    allv = np.concatenate([x, y])
    if np.all(allv == allv[0]):
        return MannWhitney(u, 1.0)
    # scipy ranks the pooled values; infinities would break its arithmetic
    # only through the statistic, so map them to a finite value above all others
    if not np.all(np.isfinite(allv)):
        fin = allv[np.isfinite(allv)]
        top = (fin.max() if fin.size else 0.0) + 1.0
        bot = (fin.min() if fin.size else 0.0) - 1.0
        x = np.where(np.isposinf(x), top, np.where(np.isneginf(x), bot, x))
        y = np.where(np.isposinf(y), top, np.where(np.isneginf(y), bot, y))
    r = _st.mannwhitneyu(x, y, alternative="two-sided", method="auto")
    if not math.isclose(float(r.statistic), u, rel_tol=1e-9, abs_tol=1e-9):
        raise AssertionError(f"U mismatch: counted {u}, scipy {r.statistic}")
    if mann_whitney_method(x.size, y.size).startswith("permutation"):
        return MannWhitney(u, _permutation_p(x, y, u))
    return MannWhitney(u, float(min(1.0, r.pvalue)))


def holm(pvalues) -> list:
    """Holm-Bonferroni adjusted p-values, in the input order.

    With the m p-values sorted ascending p_(1) <= ... <= p_(m), the adjusted
    value is ``max_{j<=i} min(1, (m - j + 1) p_(j))`` (step-down, monotone,
    capped at 1). NaN entries are not part of the family and stay NaN.

    >>> [round(p, 12) for p in holm([0.01, 0.04, 0.03, 0.005])]
    [0.03, 0.06, 0.06, 0.02]
    """
    p = np.asarray(pvalues, dtype=float).ravel()
    out = np.full(p.shape, math.nan)
    ok = np.flatnonzero(~np.isnan(p))
    m = ok.size
    if m == 0:
        return out.tolist()
    order = ok[np.argsort(p[ok], kind="stable")]
    running = 0.0
    for j, idx in enumerate(order):
        running = max(running, min(1.0, (m - j) * p[idx]))
        out[idx] = running
    return [float(v) for v in out]


def cliffs_magnitude(delta: float) -> str:
    """Conventional label of |delta|: negligible < 0.147 <= small < 0.33 <= medium < 0.474 <= large."""
    if math.isnan(delta):
        return "n/a"
    d = abs(delta)
    for limit, name in CLIFF_THRESHOLDS:
        if d < limit:
            return name
    return "large"


def cliffs_delta(a, b) -> CliffsDelta:
    """Cliff's delta ``(#(a>b) - #(a<b)) / (n_a n_b)`` and its magnitude label. NaN dropped.

    Positive when values of ``a`` tend to be larger than those of ``b``.
    """
    x, y = _clean(a), _clean(b)
    if x.size == 0 or y.size == 0:
        return CliffsDelta(math.nan, "n/a")
    gt, lt, _ = _pair_counts(x, y)
    d = (gt - lt) / float(x.size * y.size)
    return CliffsDelta(d, cliffs_magnitude(d))


def _n_for(sum_var: float, var_a: float, var_b: float, bound: float, level: float,
           n_max: int) -> Optional[int]:
    """Least n >= 2 with t_{df(n)} * sqrt(sum_var / n) < bound (Welch df, equal n)."""
    if not (bound > 0) or math.isnan(sum_var):
        return None
    if sum_var == 0.0:
        return 2
    q = 0.5 + level / 2.0

    def df(n):
        den = var_a * var_a + var_b * var_b
        return (n - 1) * sum_var * sum_var / den if den > 0 else n - 1

    def ok(n):
        return float(_st.t.ppf(q, df(n))) * math.sqrt(sum_var / n) < bound

    z = float(_st.norm.ppf(q))
    n = max(2, int(math.floor(z * z * sum_var / (bound * bound))))
    if n > n_max:
        return None
    # t > z, so the normal answer is a lower bound: step up (doubling, then bisect)
    if ok(n):
        while n > 2 and ok(n - 1):
            n -= 1
        return n
    lo, hi = n, n * 2
    while not ok(hi):
        lo, hi = hi, hi * 2
        if hi > n_max:
            return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def required_n(a, b, level: float = 0.95, half_width: float = 0.01,
               n_max: int = 10**9) -> RequiredN:
    """Trials per group needed for two planning targets, NaN ignored.

    With the observed means, sample variances s_a^2 and s_b^2 taken as the
    truth and n trials in each group, the standard error of the difference
    is ``sqrt(s_a^2/n + s_b^2/n)`` and the Welch 95 % interval half-width is
    ``t * SE`` (t at Welch's degrees of freedom for equal n). Returns

    * ``exclude_zero``: the least n >= 2 with ``t * SE(n) < |mean(a) - mean(b)|``,
      i.e. the interval of the difference would exclude zero; ``None`` when
      the difference is 0 or not estimable (a group with fewer than 2 values);
    * ``half_width``: the least n >= 2 with ``t * SE(n) < half_width`` (the
      absolute target in the metric's units: 0.01 = 1 percentage point for
      coverage in 0..1); ``None`` when not estimable.

    Both are ``None`` if they would exceed ``n_max``. Compare them with the
    trials actually run to see whether more are worth running.
    """
    x, y = _clean(a), _clean(b)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if x.size < 2 or y.size < 2:
        return RequiredN(None, None)
    va, vb = float(x.var(ddof=1)), float(y.var(ddof=1))
    sv = va + vb
    diff = abs(float(x.mean() - y.mean()))
    nz = _n_for(sv, va, vb, diff, level, n_max) if diff > 0 else None
    nh = _n_for(sv, va, vb, half_width, level, n_max)
    return RequiredN(nz, nh)


def censor_never_reached(t, limit: float = math.inf) -> np.ndarray:
    """Times with NaN ("never reached") replaced by ``limit`` (default +inf).

    For rank statistics (Mann-Whitney, Cliff's delta) of a first-passage
    time such as t90: a trial that never reached the level is censored at
    the time limit and so counts as worse (later) than every trial that
    reached it. +inf makes that strict even for a time exactly at the limit.
    """
    a = np.asarray(t, dtype=float).ravel()
    return np.where(np.isnan(a), limit, a)
