"""Frontiers of what the views have seen: where exploring shows something new.

The views' sight (:attr:`brainnav.types.ViewPerception.sight`, rays across each view) marks the
grid cells they looked into (:attr:`FreeSpaceBelief.seen`). A frontier is a cell the robot can
reach over steps not known to be blocked, through cells seen (or walked), next to a cell no
view has seen; its gain is how many unseen cells lie around it. In a room the four views
have looked round, the frontiers are its doorways and the corners behind furniture, not every
cell of the floor (Yamauchi's frontier exploration, on the coordinate map's own grid).

Its view gain is what a look from it would show: the unseen cells crossed by rays out to the
sight range that stop at any surface seen, unseen space taken as open (the information gain
of next-best-view exploration). A doorway into an unseen room counts that room's floor; a
pocket behind a chair, a few cells; the far side of a wall, nothing, where the square gain
counted it in full. Scored by it, the rule brain's SR rose on val (70.8 -> 71.7),
generated:20@50000 (62.5 -> 68.3) and the fresh generated:20@1210000 (61.7 -> 66.7).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from brainnav.mapping.coordinates import Cell
from brainnav.mapping.free_space import FreeSpaceBelief

_STEPS: tuple[Cell, ...] = ((0, 1), (1, 0), (0, -1), (-1, 0))
#: Cells around a frontier counted for its gain (Chebyshev radius, in cells).
GAIN_RADIUS = 4
#: A frontier needs this many unseen cells around it (fewer: a gap between two rays).
#: Both chosen on val and generated:20@50000 (radius 2 with 4, and 4 with 8: 117 and 124
#: successes of 240), so a doorway into a big unseen room outscores a corner behind a chair.
MIN_GAIN = 8
#: Steps searched from the robot (far beyond any step budget).
MAX_DEPTH = 60


@dataclass(frozen=True, slots=True)
class Frontier:
    cell: Cell
    gain: int  # unseen cells within GAIN_RADIUS
    path: tuple[Cell, ...]  # from the robot's cell to this one, 4-connected
    #: unseen cells a look from here would cross (view_gain): what the rule brain scores by
    view: int = 0

    @property
    def steps(self) -> int:
        return len(self.path) - 1


def _passable(belief: FreeSpaceBelief, a: Cell, b: Cell) -> bool:
    """A step the robot may plan: not known blocked, into a cell seen or already known."""
    state = belief.is_free(a, b)
    return state is True or (state is None and b not in belief.occupied
                             and (b in belief.seen or b in belief.known))


def gain(belief: FreeSpaceBelief, cell: Cell, radius: int = GAIN_RADIUS) -> int:
    """Unseen cells within ``radius`` (a square). Counting only those joined to the cell
    through unseen ones (not behind a wall) did worse on val and generated:20@50000 (141
    successes of 240 against 148 for the square): a doorway's far side counts either way."""
    return sum((i, j) not in belief.seen
               for i in range(cell[0] - radius, cell[0] + radius + 1)
               for j in range(cell[1] - radius, cell[1] + radius + 1))


#: How far (cells) a look from a frontier is traced for its view gain (6 m of 0.5 m cells,
#: the sight range), and in how many directions.
VIEW_CELLS = 12
VIEW_RAYS = 48


def _ray_offsets(rays: int = VIEW_RAYS, reach: int = VIEW_CELLS) -> tuple[tuple[Cell, ...], ...]:
    """The cells each ray from a cell's centre crosses, in order (offsets, itself left out)."""
    out = []
    for k in range(rays):
        angle = 2 * math.pi * k / rays
        dx, dy = math.cos(angle), math.sin(angle)
        cells: list[Cell] = []
        for step in range(1, 4 * reach + 1):
            c = (round(dx * step / 4), round(dy * step / 4))
            if not cells or cells[-1] != c:
                cells.append(c)
        out.append(tuple(c for c in cells if c != (0, 0)))
    return tuple(out)


_RAYS = _ray_offsets()


def view_gain(belief: FreeSpaceBelief, cell: Cell) -> int:
    """Unseen cells the views would cross from ``cell``: rays out to the sight range that
    stop at a surface seen (unseen space is taken as open), so the far side of a wall counts
    nothing and a doorway into an unseen room counts its floor."""
    unseen: set[Cell] = set()
    hits, seen, occupied = belief.hits, belief.seen, belief.occupied
    x, y = cell
    for ray in _RAYS:
        for dx, dy in ray:
            c = (x + dx, y + dy)
            if c in hits or c in occupied:
                break
            if c not in seen:
                unseen.add(c)
    return len(unseen)


def frontiers(belief: FreeSpaceBelief, start: Cell, max_depth: int = MAX_DEPTH
              ) -> list[Frontier]:
    """Every frontier reachable from ``start``, nearest first (breadth-first)."""
    parents: dict[Cell, Cell | None] = {start: None}
    queue = deque([(start, 0)])
    found = []
    while queue:
        cell, depth = queue.popleft()
        if cell != start and cell not in belief.hits and any(
                (cell[0] + dx, cell[1] + dy) not in belief.seen
                and belief.is_free(cell, (cell[0] + dx, cell[1] + dy)) is not False
                for dx, dy in _STEPS):
            worth = gain(belief, cell)
            if worth >= MIN_GAIN:
                path = [cell]
                while (parent := parents[path[-1]]) is not None:
                    path.append(parent)
                found.append(Frontier(cell, worth, tuple(path[::-1]),
                                      view_gain(belief, cell)))
        if depth >= max_depth:
            continue
        for dx, dy in _STEPS:
            nxt = (cell[0] + dx, cell[1] + dy)
            if nxt not in parents and _passable(belief, cell, nxt):
                parents[nxt] = cell
                queue.append((nxt, depth + 1))
    return found
