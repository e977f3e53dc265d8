"""The shortest paths through a task's goals: SPL's l_i (two ways) and nDTW's reference path.

:func:`reference_path` is the continuous geodesic (Habitat-style, any angle on the occupancy
grid): each goal is reached where its success region begins (within ``radius`` of an
object's footprint, of a point, of a person's body where the person starts), never at its
centre and then cut. An "any X" goal offers one footprint per object; the chain through all
goals takes the best combination of footprints jointly (every combination of the legs'
choices, each leg from where the previous one ended; not the nearest footprint leg by leg).
A motion-sequence goal's reference is the commanded motions.

:func:`lattice_reference` is the fewest moves on the agent's own action lattice from its start
pose and heading (:mod:`brainnav.tasks.lattice`, the task's events included): its length,
moves times the step length, is the R2R-style l_i on which the oracle scores SPL 1.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import cast

import numpy as np

from brainnav.scene.layout import Layout, PlacedObject
from brainnav.scene.occupancy import GeodesicResult, Geometry, geodesic_to_object
from brainnav.tasks.goals import PERSON_RADIUS, Goal, goal_orders
from brainnav.tasks.lattice import Lattice, LatticePlan, plan_best_order
from brainnav.tasks.task import motions_end
from brainnav.types import MacroAction, Pose

#: More combinations of "any X" footprints than this are searched leg by leg, best first.
MAX_COMBINATIONS = 4096
_POINT = 1e-3  # half the side of the square that stands for a point goal


@dataclass(frozen=True)
class _Footprint:
    """Just what geodesic_to_object reads of an object: its footprint corners."""

    corners: np.ndarray

    def footprint(self) -> np.ndarray:
        return self.corners


def _options(goal: Goal) -> list[tuple[np.ndarray, float]]:
    """The goal's success regions as (footprint corners, radius): one per object of an "any
    X" goal, a point's (or a person's start, with their body) as a tiny square."""
    if goal.footprints:
        return [(np.array(f, dtype=float), goal.radius) for f in goal.footprints]
    radius = goal.radius + (PERSON_RADIUS if goal.kind == "person" else 0.0)
    square = np.array([(goal.x - _POINT, goal.y - _POINT), (goal.x + _POINT, goal.y - _POINT),
                       (goal.x + _POINT, goal.y + _POINT), (goal.x - _POINT, goal.y + _POINT)])
    return [(square, radius)]


def _leg(geometry: Geometry, start: np.ndarray, option: tuple[np.ndarray, float]
         ) -> GeodesicResult:
    corners, radius = option
    return geodesic_to_object(geometry.grid, start, cast(PlacedObject, _Footprint(corners)),
                              radius)


def _motions_path(start: Pose, actions: Sequence[str], step_length: float) -> np.ndarray:
    points, pose = [(start.x, start.y)], start
    for name in actions:
        pose = motions_end(pose, [name], step_length)
        if MacroAction.parse(name).translation:
            points.append((pose.x, pose.y))
    return np.array(points, dtype=float)


def _chain(geometry: Geometry, start: Pose, goals: Sequence[Goal], choice: Sequence[int],
           step_length: float, cache: dict[tuple[float, float, int, int], GeodesicResult]
           ) -> GeodesicResult:
    here = np.array([start.x, start.y], dtype=float)
    pieces, total = [here[None, :]], 0.0
    for index, (goal, option) in enumerate(zip(goals, choice, strict=True)):
        if goal.kind == "motions":
            path = _motions_path(Pose(here[0], here[1], start.heading), goal.actions,
                                 step_length)
            leg = GeodesicResult(float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()),
                                 path)
        else:
            key = (round(float(here[0]), 6), round(float(here[1]), 6), index, option)
            if key not in cache:
                cache[key] = _leg(geometry, here, _options(goal)[option])
            leg = cache[key]
        if not math.isfinite(leg.length) or len(leg.path) == 0:
            return GeodesicResult(math.inf, np.vstack(pieces))
        total += leg.length
        pieces.append(leg.path[1:])
        here = leg.path[-1]
    return GeodesicResult(total, np.vstack(pieces))


def reference_path(layout: Layout, start: Pose, goals: Sequence[Goal],
                   step_length: float = 0.5) -> GeodesicResult:
    """Shortest length through every goal in order (the best of an any-order group's
    orders), and the path; ``inf`` if unreachable."""
    if any(g.group for g in goals):
        results = [reference_path(layout, start, [replace(goals[i], group=0) for i in order],
                                  step_length) for order in goal_orders(goals)]
        return min(results, key=lambda r: r.length)
    geometry = Geometry.for_layout(layout)
    counts = [len(_options(g)) if g.kind != "motions" else 1 for g in goals]
    cache: dict[tuple[float, float, int, int], GeodesicResult] = {}
    if math.prod(counts) <= MAX_COMBINATIONS:
        choices: Sequence[Sequence[int]] = list(itertools.product(*(range(c) for c in counts)))
    else:  # too many to try all: each leg's nearest footprint, then every first-leg choice
        choices = [(first, *[0] * (len(counts) - 1)) for first in range(counts[0])]
    best = GeodesicResult(math.inf, np.array([[start.x, start.y]], dtype=float))
    for choice in choices:
        result = _chain(geometry, start, goals, choice, step_length, cache)
        if result.length < best.length:
            best = result
    return best


@functools.lru_cache(maxsize=64)
def _lattice_plan(layout: Layout, start: tuple[float, float, float], goals: tuple[Goal, ...],
                  step_length: float) -> LatticePlan | None:
    return plan_best_order(Lattice(layout, Pose(*start), step_length), goals)[0]


def lattice_reference(layout: Layout, start: Pose, goals: Sequence[Goal],
                      step_length: float = 0.5) -> LatticePlan | None:
    """The fewest-moves plan on the agent's lattice from ``start`` (pose and heading) through
    every goal, the task's events known; None when the lattice has no way."""
    return _lattice_plan(layout, (start.x, start.y, start.heading), tuple(goals), step_length)
