"""Where a thing stands to landmarks, on the true geometry, for the relation tasks (issue 23).

The generator names a thing by a relation only where one instance of its kind satisfies it
clearly and no other comes near to: the goal by a strict reading (well within the distances
the rule brain's matcher allows, on the side by a wide margin) and every other instance by a
loose one (farther, and on the side by any margin), since the robot judges the words on
remembered positions (its estimates) as seen from where the subgoal began, the start.

Points are footprint centres ``(x, y)``; headings as everywhere, clockwise from +y.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from brainnav.geometry import rectangle_distance

Point = tuple[float, float]

#: "in front of", "behind", "left of", "right of": the goal this close to the landmark
#: (metres; the matcher allows 1.5 near radii, 1.8 m) and on its side by twice the other way.
SIDE_NEAR = 1.4
SIDE_MARGIN = 2.0
#: A landmark this close to the start has no clear sides as seen from there.
SIDE_VIEW = 1.5
#: A landmark this close to the goal stands on it or under it (the flowerpot on a table):
#: the goal is on no side of it, nor between it and another.
STACKED = 0.5
#: Another instance this close to a landmark (metres), on its side by any margin at all
#: (its own component above half the other way), would make the words ambiguous; one
#: touching it (TOUCHING: the table a flowerpot stands on) is on every side of it.
LOOSE_NEAR = 2.4
LOOSE_MARGIN = 0.5
TOUCHING = 0.8
#: "between": the landmarks 1-5 m apart, the goal within the middle half of the segment and
#: this close to it; any other within the whole segment and LOOSE_BETWEEN of it is too near.
BETWEEN_SPAN = (1.0, 5.0)
BETWEEN_OFF = 0.5
LOOSE_BETWEEN = 1.2
#: "closest to the window": the goal within this of one (metres), every other instance of
#: its kind at least CLOSER farther from every one; "farthest from": at least FARTHER nearer.
CLOSEST_REACH = 1.5
CLOSER = 1.5
FARTHER = 2.0


def side_parts(position: Point, landmark: Point, origin: Point) -> tuple[float, float]:
    """(metres beyond the landmark, metres to its right), looking at it from ``origin``."""
    lx, ly = landmark[0] - origin[0], landmark[1] - origin[1]
    length = math.hypot(lx, ly) or 1.0
    ux, uy = lx / length, ly / length
    dx, dy = position[0] - landmark[0], position[1] - landmark[1]
    return dx * ux + dy * uy, dx * uy - dy * ux


def _side_component(side: str, ahead: float, right: float) -> tuple[float, float]:
    """(the component along the side named, the other one's size)."""
    along = {"behind": ahead, "in_front_of": -ahead, "right_of": right, "left_of": -right}
    other = abs(right) if side in ("behind", "in_front_of") else abs(ahead)
    return along[side], other


def on_side(position: Point, landmark: Point, origin: Point, side: str,
            strict: bool) -> bool:
    """Whether ``position`` stands on that side of the landmark ("behind", "in_front_of",
    "left_of", "right_of") as seen from ``origin``: strictly (near, clear of the diagonals,
    the landmark neither at the origin nor stacked with the goal) or loosely (within
    LOOSE_NEAR by any margin, or touching it)."""
    distance = math.dist(position, landmark)
    along, other = _side_component(side, *side_parts(position, landmark, origin))
    if strict:
        return (STACKED < distance <= SIDE_NEAR and math.dist(landmark, origin) >= SIDE_VIEW
                and along >= SIDE_MARGIN * other and along > 0.3)
    return distance <= TOUCHING or (distance <= LOOSE_NEAR and along > 0
                                    and along >= LOOSE_MARGIN * other)


def between(position: Point, a: Point, b: Point, strict: bool) -> bool:
    """Whether ``position`` stands between landmarks at ``a`` and ``b``: strictly (landmarks
    BETWEEN_SPAN apart, the middle half of the segment, BETWEEN_OFF of it, stacked with
    neither) or loosely (anywhere along it, LOOSE_BETWEEN of it)."""
    ax, ay = b[0] - a[0], b[1] - a[1]
    length = math.hypot(ax, ay)
    if length < 0.3:
        return False
    t = ((position[0] - a[0]) * ax + (position[1] - a[1]) * ay) / (length * length)
    off = math.dist(position, (a[0] + t * ax, a[1] + t * ay))
    if strict:
        return (BETWEEN_SPAN[0] <= length <= BETWEEN_SPAN[1] and 0.25 <= t <= 0.75
                and off <= BETWEEN_OFF and min(math.dist(position, a),
                                               math.dist(position, b)) > STACKED)
    return -0.1 <= t <= 1.1 and off <= max(LOOSE_BETWEEN, 0.4 * length)


def gap(position: Point, landmarks: list[Point]) -> float:
    """Metres to the nearest landmark."""
    return min((math.dist(position, m) for m in landmarks), default=math.inf)


def clearly_extreme(goal: Point, others: list[Point], landmarks: list[Point],
                    how: str) -> bool:
    """Whether the goal is clearly the closest to a landmark ("closest", within
    CLOSEST_REACH of one, every other instance CLOSER farther) or the farthest from every
    one ("farthest", every other FARTHER nearer)."""
    if not landmarks or not others:
        return False
    mine = gap(goal, landmarks)
    theirs = [gap(o, landmarks) for o in others]
    if how == "closest":
        return mine <= CLOSEST_REACH and all(g >= mine + CLOSER for g in theirs)
    return all(g <= mine - FARTHER for g in theirs)


#: "against the wall": the goal's footprint this close to a wall (metres; the matcher allows
#: 0.35 m from the line it sees), every other instance of its kind at least LOOSE_WALL from
#: every wall. "In the corner": within CORNER_NEAR of two walls at right angles (the matcher:
#: 0.5 m), every other instance not within LOOSE_CORNER of two such.
WALL_NEAR = 0.2
LOOSE_WALL = 0.8
CORNER_NEAR = 0.3
LOOSE_CORNER = 1.0
#: Two walls this far apart in direction (degrees, 0-90) make a corner.
RIGHT_ANGLE = 60.0


def rectangles_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Metres between two filled rectangles (4 corners each, in order round): 0 when they
    touch or overlap (the nearest points of two convex shapes include a corner of one)."""
    return float(min(rectangle_distance(a, b).min(), rectangle_distance(b, a).min()))


def _near_walls(footprint: np.ndarray, walls: Sequence[tuple[np.ndarray, float]],
                reach: float) -> list[float]:
    """The directions (degrees, mod 180) of the walls within ``reach`` of a footprint;
    ``walls`` are (corners, yaw) of each wall piece."""
    return [yaw % 180.0 for corners, yaw in walls if rectangles_gap(footprint, corners) <= reach]


def by_a_wall(footprint: np.ndarray, walls: Sequence[tuple[np.ndarray, float]],
              strict: bool) -> bool:
    """Whether a footprint stands against a wall: strictly (within WALL_NEAR) or loosely
    (within LOOSE_WALL)."""
    return bool(_near_walls(footprint, walls, WALL_NEAR if strict else LOOSE_WALL))


def in_a_corner(footprint: np.ndarray, walls: Sequence[tuple[np.ndarray, float]],
                strict: bool) -> bool:
    """Whether a footprint stands in a corner: two walls at right angles within CORNER_NEAR
    (strictly) or LOOSE_CORNER (loosely)."""
    found = _near_walls(footprint, walls, CORNER_NEAR if strict else LOOSE_CORNER)
    return any(abs((a - b + 90.0) % 180.0 - 90.0) >= RIGHT_ANGLE for a in found for b in found)
