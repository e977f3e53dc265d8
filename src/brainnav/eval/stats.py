"""Intervals for the evaluation's means: a percentile bootstrap over episodes.

Why a bootstrap: SR is a mean of 0/1 outcomes and SPL a mean of bounded, skewed values; a
resampling interval needs no assumption about either, and at the sizes an evaluation has
(tens to hundreds of episodes per cell) 2,000 resamples settle the bounds to about a point.
The generator is seeded, so the same results give the same page.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

RESAMPLES = 2000
LEVEL = 0.95


def bootstrap_interval(values: Sequence[float], *, level: float = LEVEL,
                       resamples: int = RESAMPLES, seed: int = 0
                       ) -> tuple[float, float] | None:
    """The percentile bootstrap interval of the mean of the finite ``values``; None when
    fewer than two are finite (one episode has no spread to resample)."""
    finite = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if len(finite) < 2:
        return None
    rng = np.random.default_rng(seed)
    means = rng.choice(finite, size=(resamples, len(finite)), replace=True).mean(axis=1)
    tail = 100 * (1 - level) / 2
    low, high = np.percentile(means, [tail, 100 - tail])
    return float(low), float(high)


__all__ = ["LEVEL", "RESAMPLES", "bootstrap_interval"]
