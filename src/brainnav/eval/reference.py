"""The simulator's shortest path through a task's goals: SPL's l_i and nDTW's reference path.

Each goal is reached where its success region begins (within ``radius`` of an object's
footprint, of a point, of a person's body where the person starts), so l_i is the length an
agent that knew the map would have to travel; multi-goal tasks chain the legs, each starting
where the previous one ended. A motion-sequence goal's reference is the commanded motions.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

from brainnav.goals import PERSON_RADIUS, Goal
from brainnav.sim.geometry import GeodesicResult, Geometry, geodesic_to_object, shortest_path
from brainnav.sim.layout import Layout, PlacedObject
from brainnav.tasks import motions_end
from brainnav.types import MacroAction, Pose


@dataclass(frozen=True)
class _Footprint:
    """Just what geodesic_to_object reads of an object: its footprint corners."""

    corners: np.ndarray

    def footprint(self) -> np.ndarray:
        return self.corners


def _truncate(path: np.ndarray, centre: np.ndarray, radius: float) -> GeodesicResult:
    """The path up to where it first comes within ``radius`` of ``centre``."""
    if len(path) == 0:
        return GeodesicResult(math.inf, path)
    if np.linalg.norm(path[0] - centre) <= radius:
        return GeodesicResult(0.0, path[:1])
    kept = [path[0]]
    for a, b in itertools.pairwise(path):
        # first t in [0, 1] with |a + t (b - a) - c| = radius, if the segment gets there
        d, f = b - a, a - centre
        qa, qb, qc = d @ d, 2 * f @ d, f @ f - radius * radius
        disc = qb * qb - 4 * qa * qc
        if qa > 0 and disc >= 0:
            t = (-qb - math.sqrt(disc)) / (2 * qa)
            if 0 <= t <= 1:
                kept.append(a + t * d)
                break
        kept.append(b)
    points = np.array(kept)
    return GeodesicResult(float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()), points)


def _leg(geometry: Geometry, start: np.ndarray, goal: Goal) -> GeodesicResult:
    grid = geometry.grid
    if goal.footprints:
        legs = [geodesic_to_object(grid, start, cast(PlacedObject, _Footprint(np.array(f))),
                                   goal.radius) for f in goal.footprints]
        return min(legs, key=lambda leg: leg.length)
    centre = np.array([goal.x, goal.y])
    radius = goal.radius + (PERSON_RADIUS if goal.kind == "person" else 0.0)
    return _truncate(shortest_path(grid, start, centre), centre, radius)


def _motions_path(start: Pose, actions: Sequence[str], step_length: float) -> np.ndarray:
    points, pose = [(start.x, start.y)], start
    for name in actions:
        pose = motions_end(pose, [name], step_length)
        if MacroAction.parse(name).translation:
            points.append((pose.x, pose.y))
    return np.array(points, dtype=float)


def reference_path(layout: Layout, start: Pose, goals: Sequence[Goal],
                   step_length: float = 0.5) -> GeodesicResult:
    """Shortest length through every goal in order, and the path; ``inf`` if unreachable."""
    geometry = Geometry.for_layout(layout)
    here = np.array([start.x, start.y], dtype=float)
    pieces, total = [here[None, :]], 0.0
    for goal in goals:
        if goal.kind == "motions":
            path = _motions_path(Pose(here[0], here[1], start.heading), goal.actions,
                                 step_length)
            leg = GeodesicResult(float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()),
                                 path)
        else:
            leg = _leg(geometry, here, goal)
        if not math.isfinite(leg.length) or len(leg.path) == 0:
            return GeodesicResult(math.inf, np.vstack(pieces))
        total += leg.length
        pieces.append(leg.path[1:])
        here = leg.path[-1]
    return GeodesicResult(total, np.vstack(pieces))
