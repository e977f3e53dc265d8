"""Intervals for the evaluation's means: a percentile bootstrap over episodes, and a paired
bootstrap for the difference of two agents over matched episodes.

Why a bootstrap: SR is a mean of 0/1 outcomes and SPL a mean of bounded, skewed values; a
resampling interval needs no assumption about either, and at the sizes an evaluation has
(tens to hundreds of episodes per cell) 2,000 resamples settle the bounds to about a point.
The generator is seeded, so the same results give the same page.

Speed: no Python loop over resamples. A figure with few distinct values (SR's 0/1, TL in
steps) is resampled as a multinomial draw of how often each value comes up, which is the same
distribution as drawing episodes and costs (resamples x distinct values): microseconds for SR
over 600 episodes. Any other figure draws a (resamples, n) index matrix and averages the
gathered values in one NumPy call. A value that is not finite (an NE of ``inf``, an SPL of
NaN) is left out, as the aggregate's mean leaves it out. ``benchmarks/eval_intervals.py``
measures both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

RESAMPLES = 2000
LEVEL = 0.95

Interval = tuple[float, float]


#: Up to this many distinct values, resample counts per value (multinomial) rather than
#: episodes: the same distribution, at a cost that no longer grows with the episodes.
_FEW_VALUES = 64


def _as_array(values: Sequence[float | None] | np.ndarray) -> np.ndarray:
    """Values as floats; None becomes NaN (not finite: left out of the means)."""
    if isinstance(values, np.ndarray):
        return values.astype(float, copy=False)
    return np.asarray([np.nan if v is None else v for v in values], dtype=float)


def _resampled_means(finite: np.ndarray, resamples: int, seed: int) -> np.ndarray:
    """``resamples`` bootstrap means of ``finite`` (all finite, two or more)."""
    rng = np.random.default_rng(seed)
    n = len(finite)
    distinct, counts = np.unique(finite, return_counts=True)
    if len(distinct) <= _FEW_VALUES:
        drawn = rng.multinomial(n, counts / n, size=resamples)
        return np.asarray(drawn @ distinct / n, dtype=float)
    index = rng.integers(0, n, size=(resamples, n), dtype=np.int32)
    return np.asarray(finite[index].mean(axis=1), dtype=float)


def bootstrap_interval(values: Sequence[float | None] | np.ndarray, *, level: float = LEVEL,
                       resamples: int = RESAMPLES, seed: int = 0) -> Interval | None:
    """The percentile bootstrap interval of the mean of the finite ``values``; None when
    fewer than two are finite (one episode has no spread to resample)."""
    array = _as_array(values)
    finite = array[np.isfinite(array)]
    if len(finite) < 2:
        return None
    if finite.min() == finite.max():  # no spread: every resample has the same mean
        return float(finite[0]), float(finite[0])
    tail = 100 * (1 - level) / 2
    low, high = np.percentile(_resampled_means(finite, resamples, seed), [tail, 100 - tail])
    return float(low), float(high)


def bootstrap_intervals(matrix: np.ndarray, *, level: float = LEVEL,
                        resamples: int = RESAMPLES, seed: int = 0
                        ) -> list[Interval | None]:
    """:func:`bootstrap_interval` of each row of ``matrix`` (figures, episodes)."""
    values = np.atleast_2d(np.asarray(matrix, dtype=float))
    return [bootstrap_interval(row, level=level, resamples=resamples, seed=seed)
            for row in values]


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
