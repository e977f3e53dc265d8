"""Hallucination noise: seeded, and it changes what is perceived."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brainnav.interfaces import Capability
from brainnav.perception.noise import NoiseRates, NoisyPerceiver
from brainnav.types import (
    Direction,
    Observation,
    PerceivedObject,
    Perception,
    Pose,
    View,
    ViewPerception,
)


class _Fixed:
    """A perceiver that always reports the same rich scene."""

    name = "fixed"
    requires: frozenset[Capability] = frozenset()

    def perceive(self, observation: Observation) -> Perception:
        views = []
        for d in Direction:
            objects = tuple(PerceivedObject(category=c, distance=1.0 + i, bearing=10.0 * i)
                            for i, c in enumerate(("chair", "table", "door")))
            views.append(ViewPerception(d, 90.0 * int(d), objects, walkable=int(d) % 2 == 0,
                                        free_distance=2.0 + int(d)))
        return Perception(tuple(views))


def _observation() -> Observation:
    rgb = np.zeros((4, 4, 3), dtype=np.uint8)
    return Observation(tuple(View(d, 90.0 * int(d), rgb) for d in Direction), Pose(0, 0))


def _run(level: float, seed: int, calls: int = 20) -> list[Perception]:
    noisy = NoisyPerceiver(_Fixed(), level, seed)
    return [noisy.perceive(_observation()) for _ in range(calls)]


def test_same_seed_same_errors_other_seed_other_errors() -> None:
    assert _run(0.8, 3) == _run(0.8, 3)
    assert _run(0.8, 3) != _run(0.8, 4)


def test_level_zero_changes_nothing() -> None:
    clean = _Fixed().perceive(_observation())
    assert all(p == clean for p in _run(0.0, 1, 3))


def test_noise_makes_every_kind_of_error() -> None:
    clean = _Fixed().perceive(_observation())
    noisy = _run(1.0, 7, calls=60)
    counts = {"missed": 0, "phantom": 0, "walkable": 0, "distance": 0, "mirrored": 0}
    for perception in noisy:
        for view, truth in zip(perception.views, clean.views, strict=True):
            names = [o.category for o in view.objects]
            counts["missed"] += len(names) < 3 or names[:3] != ["chair", "table", "door"]
            counts["phantom"] += len(view.objects) > len(truth.objects)
            counts["walkable"] += view.walkable != truth.walkable
            counts["distance"] += any(not math.isclose(o.distance or 0, t.distance or 0)
                                      for o, t in zip(view.objects, truth.objects,
                                                      strict=False))
            counts["mirrored"] += any(o.bearing < 0 for o in view.objects)
            assert view.description  # re-described after the errors
    assert all(v > 0 for v in counts.values()), counts


def test_rates_grow_with_the_level_and_saturate() -> None:
    assert NoiseRates.at(0.5).miss < NoiseRates.at(1.0).miss
    assert NoiseRates.at(100).miss == 1.0
    with pytest.raises(ValueError):
        NoisyPerceiver(_Fixed(), -1, 0)


def test_noise_requires_what_the_wrapped_perceiver_requires() -> None:
    from brainnav.perception import GroundTruthPerceiver

    assert NoisyPerceiver(_Fixed(), 0.5).requires == frozenset()
    wrapped = NoisyPerceiver(GroundTruthPerceiver(), 0.5)
    assert wrapped.requires == frozenset({Capability.SIM_TRUTH})


def test_the_runner_wraps_the_perceiver(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from brainnav.compose import Composer
    from brainnav.runner import RunOptions

    perceiver = Composer(RunOptions(hallucination=0.5).setup()).perceiver()
    assert isinstance(perceiver, NoisyPerceiver)
