"""Frontiers of what the views have seen: where exploring shows something new.

The views' sight (:attr:`brainnav.types.ViewPerception.sight`, rays across each view) marks the
grid cells they looked into (:attr:`FreeSpaceBelief.seen`). A frontier is a cell the robot can
reach over steps not known to be blocked, through cells seen (or walked), next to a cell no
view has seen; its gain is how many unseen cells lie around it. In a room the four views
have looked round, the frontiers are its doorways and the corners behind furniture, not every
cell of the floor (Yamauchi's frontier exploration, on the coordinate map's own grid).
"""

from __future__ import annotations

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
                found.append(Frontier(cell, worth, tuple(path[::-1])))
        if depth >= max_depth:
            continue
        for dx, dy in _STEPS:
            nxt = (cell[0] + dx, cell[1] + dy)
            if nxt not in parents and _passable(belief, cell, nxt):
                parents[nxt] = cell
                queue.append((nxt, depth + 1))
    return found
