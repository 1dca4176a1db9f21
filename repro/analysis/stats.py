"""Statistics over seeds: pure functions of arrays, randomness only through an explicit generator.

Every bootstrap takes a ``numpy.random.Generator``. :func:`rng_for` makes one from a string key
(``zlib.crc32`` of the key plus a fixed constant), so a table computed in any order, in any
process, draws the same resamples for the same group and its bytes never change.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable

import numpy as np

#: Added to the CRC-32 of a group key to seed that group's bootstrap generator.
BOOTSTRAP_SEED = 20_070_401


def rng_for(key: str) -> np.random.Generator:
    """The bootstrap generator of group ``key``: ``default_rng(BOOTSTRAP_SEED + crc32(key))``."""
    return np.random.default_rng(BOOTSTRAP_SEED + zlib.crc32(key.encode("utf-8")))


def _as_1d(samples) -> np.ndarray:
    x = np.asarray(samples, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"expected a 1-d sample, got shape {x.shape}")
    return x


def bootstrap_ci(
    samples, rng: np.random.Generator, n_boot: int = 2000, level: float = 0.95
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean.

    samples: shape (n,). Draws ``n_boot`` resamples of size n with replacement and returns the
    ``(1 - level) / 2`` and ``(1 + level) / 2`` quantiles of their means, clipped to the sample's
    range (a mean of resampled values cannot leave it; the clip only removes rounding, so a
    constant sample gets exactly that constant). n == 1 gives ``(x, x)``, n == 0 ``(nan, nan)``.
    """
    x = _as_1d(samples)
    n = x.size
    if n == 0:
        return (float("nan"), float("nan"))
    if n == 1:
        return (float(x[0]), float(x[0]))
    means = x[rng.integers(0, n, size=(n_boot, n))].mean(axis=1)
    low, high = np.quantile(means, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    lo_bound, hi_bound = x.min(), x.max()
    return (float(np.clip(low, lo_bound, hi_bound)), float(np.clip(high, lo_bound, hi_bound)))


def summarize(
    values, rng: np.random.Generator, n_boot: int = 2000, level: float = 0.95
) -> dict[str, float | int]:
    """Mean, standard deviation (ddof=1; 0 for n == 1), bootstrap interval and n of a sample.

    values: shape (n,). Non-finite entries (a run that wrote ``nan``) are left out and not
    counted in ``n``. Returns ``dict(mean, std, ci_low, ci_high, n)``; all nan when n == 0.
    """
    x = _as_1d(values)
    x = x[np.isfinite(x)]
    n = int(x.size)
    if n == 0:
        nan = float("nan")
        return {"mean": nan, "std": nan, "ci_low": nan, "ci_high": nan, "n": 0}
    low, high = bootstrap_ci(x, rng, n_boot=n_boot, level=level)
    std = float(x.std(ddof=1)) if n > 1 else 0.0
    return {"mean": float(x.mean()), "std": std, "ci_low": low, "ci_high": high, "n": n}


def auc(episodes, values) -> float | np.ndarray:
    """Area under a learning curve, taken as the mean over its evaluation points.

    episodes: shape (k,), strictly increasing evaluation points (checked, not used as weights:
    the points are evenly spaced in every protocol of the paper). values: shape (k,) or
    (..., k); the mean is over the last axis, so (n_seeds, k) gives one AUC per seed, (n_seeds,).
    """
    x = _as_1d(episodes)
    y = np.asarray(values, dtype=float)
    if y.shape[-1:] != x.shape:
        raise ValueError(f"values shape {y.shape} does not end in episodes shape {x.shape}")
    if x.size == 0:
        raise ValueError("a learning curve needs at least one evaluation point")
    if np.any(np.diff(x) <= 0):
        raise ValueError("episodes must be strictly increasing")
    result = y.mean(axis=-1)
    return float(result) if result.ndim == 0 else result


def interpolate_curve(x, y, grid) -> np.ndarray:
    """A learning curve resampled onto ``grid`` by linear interpolation (``np.interp``).

    x: shape (k,), non-decreasing (where x repeats, the last point wins: the latest evaluation at
    that abscissa); y: shape (k,); grid: shape (g,), expected inside ``[x[0], x[-1]]`` (outside
    it ``np.interp`` holds the end values). Returns shape (g,).
    """
    x, y, grid = _as_1d(x), _as_1d(y), _as_1d(grid)
    if x.shape != y.shape or x.size == 0:
        raise ValueError(f"x and y must have the same non-empty shape, got {x.shape}, {y.shape}")
    if np.any(np.diff(x) < 0):
        raise ValueError("x must be non-decreasing")
    keep = np.append(x[1:] != x[:-1], True)  # last of each run of equal x
    return np.interp(grid, x[keep], y[keep])


def bootstrap_difference_ci(
    a,
    b,
    statistic: Callable[[np.ndarray], np.ndarray],
    rng: np.random.Generator,
    n_boot: int = 2000,
    level: float = 0.95,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic(a) - statistic(b)`` for independent samples.

    a: shape (n, ...), b: shape (m, ...); rows (seeds) are resampled with replacement, each
    sample on its own. ``statistic`` is vectorised over resamples: it maps shape (B, n, ...) to
    (B,) (the point value is ``statistic(a[None])[0]``). If n == m == 1 the interval is the point
    difference; if either sample is empty, ``(nan, nan)``.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n, m = len(a), len(b)
    if n == 0 or m == 0:
        return (float("nan"), float("nan"))
    if n == 1 and m == 1:
        d = float(statistic(a[None])[0] - statistic(b[None])[0])
        return (d, d)
    diffs = (statistic(a[rng.integers(0, n, size=(n_boot, n))])
             - statistic(b[rng.integers(0, m, size=(n_boot, m))]))
    low, high = np.quantile(diffs, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return (float(low), float(high))


def independent_difference_ci(
    a, b, rng: np.random.Generator, n_boot: int = 2000, level: float = 0.95
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``mean(a) - mean(b)``, a and b independent samples.

    a: shape (n,), b: shape (m,), e.g. one AUC per seed of each condition: each sample is
    resampled on its own, vectorised. n == m == 1 gives the point difference; an empty sample
    gives ``(nan, nan)``.
    """
    a, b = _as_1d(a), _as_1d(b)
    n, m = a.size, b.size
    if n == 0 or m == 0:
        return (float("nan"), float("nan"))
    if n == 1 and m == 1:
        d = float(a[0] - b[0])
        return (d, d)
    ma = a[rng.integers(0, n, size=(n_boot, n))].mean(axis=1)
    mb = b[rng.integers(0, m, size=(n_boot, m))].mean(axis=1)
    low, high = np.quantile(ma - mb, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return (float(low), float(high))


def paired_difference_ci(
    a, b, rng: np.random.Generator, n_boot: int = 2000, level: float = 0.95
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``mean(a - b)`` for paired samples: a and b of shape
    (n,), pair i is ``(a[i], b[i])`` (e.g. the two conditions of seed i, which share seed i's
    evaluation set); pairs are resampled together. n == 1 gives the point difference; n == 0
    ``(nan, nan)``."""
    a, b = _as_1d(a), _as_1d(b)
    if a.size != b.size:
        raise ValueError("paired samples need the same length")
    if a.size == 0:
        return (float("nan"), float("nan"))
    d = a - b
    if d.size == 1:
        return (float(d[0]), float(d[0]))
    means = d[rng.integers(0, d.size, size=(n_boot, d.size))].mean(axis=1)
    low, high = np.quantile(means, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return (float(low), float(high))


def seed_difference_ci(a: dict, b: dict, rng: np.random.Generator, n_boot: int = 2000,
                       level: float = 0.95) -> tuple[float, float]:
    """Interval of mean(a) - mean(b) for per-seed values ``{seed: value}`` of two conditions:
    paired by seed when both hold the same seeds (the conditions of a seed share its
    evaluation placements, tie-breaks and recognition demonstrations), else independent."""
    if a and set(a) == set(b):
        keys = sorted(a)
        return paired_difference_ci([a[k] for k in keys], [b[k] for k in keys], rng, n_boot,
                                    level)
    return independent_difference_ci(list(a.values()), list(b.values()), rng, n_boot, level)
