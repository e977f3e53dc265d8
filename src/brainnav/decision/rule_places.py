"""Walls, corners and "under" for the rule brain, told from the map and the footprints.

"The bookshelf against the wall", "the trash can in the corner", "the table in the middle of
the room": the map keeps where sight rays ended (``MapState.surface_points``), walls and things
alike. What a perceived thing's footprint covers is that thing (:func:`structure`); the rest is
structure: walls, and whatever the perceiver did not report. A candidate stands against a wall
when a straight run of structure (a line of :data:`MIN_POINTS` points, :data:`LINE_WIDTH`
thick, at least :data:`MIN_SPAN` long, that goes on past the candidate's ends: a wall is longer
than the thing by it, its own face is not) lies within :data:`WALL_GAP` of its footprint on one
side; in a corner when two such runs lie within :data:`CORNER_GAP` on sides roughly at right
angles (:data:`CORNER_ANGLES` apart, the walls by one thing square to each other: :data:`SQUARE`);
in the middle when none lies within :data:`MIDDLE_CLEAR`.

The wall behind a thing is hidden by it; the run beside it, on the same line, is what the views
show, so the lines are looked for in bands along each side, out past the ends. A thing as shallow
as a door or a window (:data:`FLAT`) is part of its wall's line, never an explanation of it.

Without footprints (a perceiver that cannot tell them: a vision model's words) nothing is told
apart: every surface counts, furniture too, and a candidate is a small square at its remembered
position; the matcher then prefers the candidates that fit rather than insisting, and says so.

"Under" and "on": a thing whose footprint centre lies within the landmark's footprint (with
:data:`STACK_MARGIN`), below its top ("under") or at it or above ("on").
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from brainnav.memory import RememberedObject
from brainnav.memory.hippocampus import FLAT
from brainnav.types import Footprint, heading_vector

Point = tuple[float, float]

#: A surface point this close to a perceived thing's footprint is that thing (metres): the
#: footprint centre is an estimate, the surface is sampled at the grain of the map.
EXPLAIN_MARGIN = 0.2
#: "against the wall": a wall's line this close to the footprint (metres).
WALL_GAP = 0.35
#: "in the corner": two walls at right angles, each this close.
CORNER_GAP = 0.5
#: "in the middle of the room": no wall this close.
MIDDLE_CLEAR = 1.0
#: A wall's points: within this band of a line, at least MIN_POINTS of them over MIN_SPAN
#: metres along it, and at least BEYOND_POINTS of them BEYOND metres past an end of the thing.
LINE_WIDTH = 0.12
MIN_POINTS = 7
MIN_SPAN = 0.9
BEYOND = 0.15
BEYOND_POINTS = 3
#: How far along a side, past the thing's ends, its wall is looked for (metres), and the
#: gap along it that ends a run (a wall hidden behind a thing against it, or a doorway, may
#: leave one as long; two walls apart that a band crosses leave a longer one).
ALONG = 2.5
RUN_GAP = 1.0
#: The outward directions tried (degrees apart), and how far apart two walls' directions must
#: be to count as two (else the weaker is the stronger one seen askew).
ANGLE_STEP = 5
DISTINCT = 35.0
#: A building's walls meet at right angles: past the strongest wall by a thing, another
#: counts only within this many degrees of a right angle (or a straight one) to it (a band
#: askew across one wall's points, or a stray run of unexplained surface, is none).
SQUARE = 15.0
#: Corner: the two walls' directions this far apart (degrees).
CORNER_ANGLES = (70.0, 110.0)
#: A candidate with no footprint: a square this wide at its remembered position.
POINT_SIZE = 0.3
#: "Under" / "on": the thing's footprint centre within the landmark's footprint grown by this.
STACK_MARGIN = 0.15


@dataclass(frozen=True, slots=True)
class Rect:
    """A footprint in the odometry frame: centre, width x depth, depth axis along ``facing``."""

    centre: Point
    width: float
    depth: float
    facing: float = 0.0

    @classmethod
    def of(cls, obj: RememberedObject) -> Rect | None:
        """The object's footprint where the perceiver told it; None else (or unplaced)."""
        if obj.footprint is None or obj.centre is None:
            return None
        return cls(obj.centre, obj.footprint.width, obj.footprint.depth, obj.footprint.facing)

    @classmethod
    def around(cls, position: Point) -> Rect:
        return cls(position, POINT_SIZE, POINT_SIZE)

    def corners(self) -> np.ndarray:
        fx, fy = heading_vector(self.facing)
        rx, ry = fy, -fx
        w, d = self.width / 2, self.depth / 2
        cx, cy = self.centre
        return np.array([[cx + sx * w * rx + sy * d * fx, cy + sx * w * ry + sy * d * fy]
                         for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Metres from each point (N, 2) to the filled rectangle (0 inside)."""
        fx, fy = heading_vector(self.facing)
        rel = points - np.array(self.centre)
        along_front = rel @ np.array([fx, fy])
        along_right = rel @ np.array([fy, -fx])
        out_w = np.maximum(np.abs(along_right) - self.width / 2, 0.0)
        out_d = np.maximum(np.abs(along_front) - self.depth / 2, 0.0)
        return np.asarray(np.hypot(out_w, out_d))


@dataclass(frozen=True, slots=True)
class Wall:
    """A straight run of structure beside a footprint: ``normal`` the heading from the thing
    out to it (degrees), ``gap`` metres from the footprint's side to its line."""

    normal: float
    gap: float
    points: int


def structure(points: Sequence[Point], objects: Iterable[RememberedObject]) -> np.ndarray:
    """The surface points (N, 2) no perceived thing's footprint explains: walls, and what the
    perceiver did not report."""
    array = np.asarray(points, dtype=float).reshape(-1, 2)
    keep = np.ones(len(array), dtype=bool)
    for obj in objects:
        rect = Rect.of(obj)
        if rect is None or rect.depth <= FLAT or not len(array):
            continue
        keep &= rect.distances(array) > EXPLAIN_MARGIN
    return array[keep]


def walls_beside(rect: Rect, points: np.ndarray, reach: float) -> list[Wall]:
    """The walls whose lines lie within ``reach`` of the footprint, strongest first, each
    direction once (:data:`DISTINCT`)."""
    if not len(points):
        return []
    corners = rect.corners()
    found: list[Wall] = []
    for angle in range(0, 360, ANGLE_STEP):
        nx, ny = heading_vector(float(angle))
        normal = np.array([nx, ny])
        side = np.array([ny, -nx])
        face = float((corners @ normal).max())
        ends = corners @ side
        low, high = float(ends.min()), float(ends.max())
        out = points @ normal - face
        along = points @ side
        band = (out >= -LINE_WIDTH / 2) & (out <= reach + LINE_WIDTH / 2) \
            & (along >= low - ALONG) & (along <= high + ALONG)
        if band.sum() < MIN_POINTS:
            continue
        line = _line(out[band], along[band], low, high)
        if line is not None:
            found.append(Wall(float(angle), *line))
    found.sort(key=lambda w: (-w.points, w.gap))
    kept: list[Wall] = []
    for wall in found:
        square = not kept or _apart(wall.normal % 90.0, kept[0].normal % 90.0) <= SQUARE \
            or _apart(wall.normal % 90.0, kept[0].normal % 90.0) >= 90.0 - SQUARE
        if square and all(_apart(wall.normal, k.normal) >= DISTINCT for k in kept):
            kept.append(wall)
    return kept


def _line(out: np.ndarray, along: np.ndarray, low: float,
          high: float) -> tuple[float, int] | None:
    """The densest LINE_WIDTH band of points across ``out`` that makes a wall: (its gap,
    its points), or None. Only the run of the band's points that reaches the thing counts
    (:func:`_run_by`): bits of two far walls that a band askew happens to cross are none."""
    order = np.argsort(out)
    out, along = out[order], along[order]
    best: tuple[float, int] | None = None
    j = 0
    for i in range(len(out)):
        while out[j] < out[i] - LINE_WIDTH:
            j += 1
        if i + 1 - j < MIN_POINTS or (best is not None and i + 1 - j <= best[1]):
            continue
        members = _run_by(along[j:i + 1], low, high)
        count = len(members)
        if count < MIN_POINTS or (best is not None and count <= best[1]):
            continue
        beyond = int(((members < low - BEYOND) | (members > high + BEYOND)).sum())
        if members.max() - members.min() >= MIN_SPAN and beyond >= BEYOND_POINTS:
            best = (max(float(np.median(out[j:i + 1])), 0.0), count)
    return best


def _run_by(along: np.ndarray, low: float, high: float) -> np.ndarray:
    """The points of a line that run on, no gap over RUN_GAP, from the thing's own stretch
    of it (``low`` to ``high``, which the thing hides): a wall by the thing, not one
    farther along."""
    points = np.sort(along)
    start, end = low, high
    grew = True
    while grew:
        grew = False
        before = points[(points < start) & (points >= start - RUN_GAP)]
        after = points[(points > end) & (points <= end + RUN_GAP)]
        if len(before):
            start, grew = float(before.min()), True
        if len(after):
            end, grew = float(after.max()), True
    return points[(points >= start) & (points <= end)]


def _apart(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def place_fits(rect: Rect, place: str, points: np.ndarray) -> bool:
    """Whether a footprint stands so to the structure: against a wall ("wall"), in a corner
    ("corner") or clear of every wall ("middle")."""
    if place == "middle":
        return not walls_beside(rect, points, MIDDLE_CLEAR)
    if place == "corner":
        walls = walls_beside(rect, points, CORNER_GAP)
        return any(CORNER_ANGLES[0] <= _apart(a.normal, b.normal) <= CORNER_ANGLES[1]
                   for i, a in enumerate(walls) for b in walls[i + 1:])
    return bool(walls_beside(rect, points, WALL_GAP))


def stacked(thing: RememberedObject, landmark: RememberedObject, how: str) -> bool | None:
    """ "The box under the table" / "the plant on the table", by footprints and heights:
    the thing's footprint centre within the landmark's footprint, below its top ("under") or
    at it and above ("on"); None when either has no footprint (the caller falls back on the
    centres and says so)."""
    mine, theirs = Rect.of(thing), Rect.of(landmark)
    if mine is None or theirs is None:
        return None
    assert thing.footprint is not None and landmark.footprint is not None
    if float(theirs.distances(np.array([mine.centre]))[0]) > STACK_MARGIN:
        return False
    return _below(thing.footprint, landmark.footprint) if how == "under" else \
        not _below(thing.footprint, landmark.footprint)


def _below(thing: Footprint, landmark: Footprint) -> bool:
    """Standing under the landmark's top (a box under a table), not on it."""
    return thing.base < landmark.top - 0.05 and thing.top <= landmark.top + 0.05
