"""Hallucination noise: a wrapper that makes any perceiver err like a vision model does.

``NoisyPerceiver(inner, level, seed)`` perturbs what ``inner`` reports, with every error's
chance and size growing with ``level`` (0 = none, 1 = heavy; larger values saturate the
probabilities). The errors are the spatial hallucinations vision models make:

- distance error: each object's distance and each view's free distance scaled by a random
  factor ``exp(N(0, DISTANCE_SIGMA * level))``;
- missed objects: each object dropped with probability ``MISS * level``;
- phantom objects: each view gains, with probability ``PHANTOM * level``, an object that is
  not there (a category seen elsewhere in the observation, or a common one);
- wrong walkability: each view's walkable flag flipped with probability ``WALKABLE * level``;
- left/right confusion: with probability ``LEFT_RIGHT * level`` per observation, the left and
  right views swap their contents and every bearing changes sign.

The noise is seeded: the same (seed, sequence of observations) always gives the same errors,
whatever else runs in the process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from brainnav.perception.base import Perceiver, describe_view
from brainnav.types import Direction, Observation, PerceivedObject, Perception, ViewPerception

DISTANCE_SIGMA = 0.35
MISS = 0.3
PHANTOM = 0.2
WALKABLE = 0.15
LEFT_RIGHT = 0.15
#: Phantoms are drawn from what was seen, else from things instructions often ask for.
COMMON = ("chair", "table", "door", "trash_can", "plant", "cabinet", "window", "box", "person")


@dataclass(frozen=True, slots=True)
class NoiseRates:
    """The per-error probabilities and sizes at one level."""

    distance_sigma: float
    miss: float
    phantom: float
    walkable: float
    left_right: float

    @classmethod
    def at(cls, level: float) -> NoiseRates:
        def p(rate: float) -> float:
            return min(1.0, max(0.0, rate * level))

        return cls(DISTANCE_SIGMA * max(level, 0.0), p(MISS), p(PHANTOM), p(WALKABLE),
                   p(LEFT_RIGHT))


class NoisyPerceiver:
    """Wraps a perceiver and adds seeded spatial hallucinations (see the module doc)."""

    def __init__(self, inner: Perceiver, level: float, seed: int = 0) -> None:
        if level < 0:
            raise ValueError("the hallucination level must be 0 or more")
        self.inner = inner
        self.level = level
        self.seed = seed
        self.rates = NoiseRates.at(level)
        self.name = f"{inner.name}+noise{level:g}"
        self.requires = inner.requires  # the noise needs nothing the inner perceiver does not
        self._calls = 0

    def perceive(self, observation: Observation) -> Perception:
        clean = self.inner.perceive(observation)
        # one generator per call, keyed by (seed, call): reproducible and order-independent
        rng = np.random.default_rng([self.seed, self._calls, 0x5EED])
        self._calls += 1
        if self.level <= 0:
            return clean
        seen = sorted({o.category for v in clean.views for o in v.objects}) or list(COMMON)
        views = [self._view(v, rng, seen) for v in clean.views]
        if len(views) == 4 and rng.random() < self.rates.left_right:
            views = _swap_left_right(views)
        return Perception(tuple(_described(v) for v in views))

    def _view(self, view: ViewPerception, rng: np.random.Generator,
              seen: list[str]) -> ViewPerception:
        rates = self.rates
        objects = [self._distort(o, rng) for o in view.objects if rng.random() >= rates.miss]
        if rng.random() < rates.phantom:
            category = seen[int(rng.integers(len(seen)))]
            objects.append(PerceivedObject(category=category,
                                           distance=float(rng.uniform(1.0, 5.0)),
                                           bearing=float(rng.uniform(-30.0, 30.0))))
        free = view.free_distance * self._factor(rng)
        walkable = view.walkable
        if rng.random() < rates.walkable:
            walkable = not walkable
            # a hallucinated way is reported as at least one step long, a missed one as short
            free = max(free, 0.6) if walkable else min(free, 0.3)
        return replace(view, objects=tuple(objects), walkable=walkable,
                       free_distance=round(free, 3))

    def _factor(self, rng: np.random.Generator) -> float:
        sigma = self.rates.distance_sigma
        return math.exp(float(rng.normal(0.0, sigma))) if sigma > 0 else 1.0

    def _distort(self, obj: PerceivedObject, rng: np.random.Generator) -> PerceivedObject:
        factor = self._factor(rng)
        if obj.distance is None:
            return obj
        return replace(obj, distance=round(obj.distance * factor, 3))


def _swap_left_right(views: list[ViewPerception]) -> list[ViewPerception]:
    """The left view's contents reported as the right's and back; bearings mirrored."""
    left, right = views[int(Direction.LEFT)], views[int(Direction.RIGHT)]

    def mirrored(source: ViewPerception, slot: ViewPerception) -> ViewPerception:
        return replace(slot, objects=tuple(replace(o, bearing=-o.bearing)
                                           for o in source.objects),
                       walkable=source.walkable, free_distance=source.free_distance)

    swapped = list(views)
    swapped[int(Direction.LEFT)] = mirrored(right, left)
    swapped[int(Direction.RIGHT)] = mirrored(left, right)
    for index in (int(Direction.FRONT), int(Direction.BACK)):
        view = swapped[index]
        swapped[index] = replace(view, objects=tuple(replace(o, bearing=-o.bearing)
                                                     for o in view.objects))
    return swapped


def _described(view: ViewPerception) -> ViewPerception:
    return replace(view, description=describe_view(view))
