"""Intervals for the evaluation's means: a percentile bootstrap over episodes, and a paired
bootstrap for the difference of two agents over matched episodes.

Why a bootstrap: SR is a mean of 0/1 outcomes and SPL a mean of bounded, skewed values; a
resampling interval needs no assumption about either, and at the sizes an evaluation has
(tens to hundreds of episodes per cell) 2,000 resamples settle the bounds to about a point.
The generator is seeded, so the same results give the same page.

Speed: one resampling draws a (resamples, n) index matrix once and takes every statistic
from it with NumPy (no Python loop over resamples), so a cell of 600 episodes and several
metrics costs a few milliseconds (``benchmarks/`` measures it). A value that is not finite
(an NE of ``inf``, an SPL of NaN) is left out of the mean of each resample, as the
aggregate's mean leaves it out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

RESAMPLES = 2000
LEVEL = 0.95

Interval = tuple[float, float]


def _indices(n: int, resamples: int, seed: int) -> np.ndarray:
    """The bootstrap's (resamples, n) draw of episode indices; int32 halves the memory."""
    rng = np.random.default_rng(seed)
    return rng.integers(0, n, size=(resamples, n), dtype=np.int32)


def _bounds(means: np.ndarray, level: float) -> np.ndarray:
    """Percentile bounds per row of ``means`` (metrics, resamples) -> (metrics, 2); NaN where
    a metric had no finite value in some resample (percentiles then skip those)."""
    tail = 100 * (1 - level) / 2
    with np.errstate(all="ignore"):
        return np.nanpercentile(means, [tail, 100 - tail], axis=1).T


def _as_array(values: Sequence[float | None] | np.ndarray) -> np.ndarray:
    """Values as floats; None becomes NaN (not finite: left out of the means)."""
    if isinstance(values, np.ndarray):
        return values.astype(float, copy=False)
    return np.asarray([np.nan if v is None else v for v in values], dtype=float)


def bootstrap_intervals(matrix: np.ndarray, *, level: float = LEVEL,
                        resamples: int = RESAMPLES, seed: int = 0
                        ) -> list[Interval | None]:
    """The percentile bootstrap interval of the mean of each row of ``matrix`` (metrics,
    episodes), all rows resampled with the same episode draw (the columns are episodes, so
    the metrics of one cell stay together). A row with fewer than two finite values: None."""
    values = np.atleast_2d(np.asarray(matrix, dtype=float))
    rows, n = values.shape
    finite = np.isfinite(values)
    counts = finite.sum(axis=1)
    if n < 2 or not (counts >= 2).any():
        return [None] * rows
    index = _indices(n, resamples, seed)
    clean = np.where(finite, values, 0.0)
    # (metrics, resamples): the sum of the finite values drawn over how many were drawn
    sums = clean[:, index].sum(axis=2)
    drawn = finite[:, index].sum(axis=2)
    with np.errstate(all="ignore"):
        means = np.where(drawn > 0, sums / np.maximum(drawn, 1), np.nan)
    bounds = _bounds(means, level)
    return [(float(low), float(high)) if counts[k] >= 2 and np.isfinite(low) else None
            for k, (low, high) in enumerate(bounds)]


def bootstrap_interval(values: Sequence[float | None] | np.ndarray, *, level: float = LEVEL,
                       resamples: int = RESAMPLES, seed: int = 0) -> Interval | None:
    """The percentile bootstrap interval of the mean of the finite ``values``; None when
    fewer than two are finite (one episode has no spread to resample)."""
    array = _as_array(values)
    finite = array[np.isfinite(array)]
    if len(finite) < 2:
        return None
    return bootstrap_intervals(finite[None, :], level=level, resamples=resamples,
                               seed=seed)[0]


def paired_difference(treated: Sequence[float] | np.ndarray,
                      baseline: Sequence[float] | np.ndarray, *, level: float = LEVEL,
                      resamples: int = RESAMPLES, seed: int = 0
                      ) -> tuple[float, Interval | None]:
    """The mean of ``treated - baseline`` over matched pairs (the same task and trial, so
    the same start and the same people) and its paired-bootstrap interval: the pairs are
    resampled whole, so what both share (a task's difficulty) cancels. Pairs where either
    value is not finite are left out. The mean is NaN when no pair is left; the interval
    None below two pairs."""
    a, b = _as_array(treated), _as_array(baseline)
    if a.shape != b.shape:
        raise ValueError(f"paired values need the same length: {a.shape} and {b.shape}")
    difference = a - b
    difference = difference[np.isfinite(difference)]
    if not len(difference):
        return float("nan"), None
    return float(difference.mean()), bootstrap_interval(difference, level=level,
                                                        resamples=resamples, seed=seed)


__all__ = ["LEVEL", "RESAMPLES", "Interval", "bootstrap_interval", "bootstrap_intervals",
           "paired_difference"]
