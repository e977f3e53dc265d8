"""The free-space belief on the coordinate grid, and A* over it.

The dual map's connections say which ways between places are open or blocked; perception's
free distances say more (a view free for 2 m frees two cells ahead and blocks the third).
Unknown ways are assumed open at a higher cost, so a planner heads for goals through
unexplored space and re-plans when it learns otherwise. The dual map keeps the one belief
(:class:`~brainnav.mapping.DualMap` feeds it); decision centers ask it for routes through
:meth:`~brainnav.mapping.MapState.route`.
"""

from __future__ import annotations

import heapq
import math
from collections import Counter
from collections.abc import Iterable

from brainnav.mapping.coordinates import QUARTER_STEPS, Cell, cell_of, cell_position
from brainnav.types import heading_vector

_STEPS: tuple[Cell, ...] = ((0, 1), (1, 0), (0, -1), (-1, 0))
UNKNOWN_COST = 1.4
#: How far from the known cells a plan may wander through unknown space.
SEARCH_MARGIN = 8
#: Cells one view's free distance may free (the rays are trusted no further).
RAY_CELLS = 8
#: How far a view's sight marks cells as seen (metres), and the spacing of its samples.
SIGHT_RANGE = 6.0
SIGHT_STEP = 0.2
#: A sight ray ending this close to a cell's centre marks the cell occupied (metres): the body
#: cannot stand there. Farther, the surface may be at the cell's edge.
OCCUPIED_GAP = 0.2
#: A ray clears an occupied cell only this far (metres) short of where it ends.
CLEAR_SHORT = 0.4
#: An unknown step into a cell a view saw clear.
SEEN_COST = 1.2
#: How often sight may clear a cell of being occupied (a person walked on), before a cell it
#: keeps flipping stays occupied until walked on.
SIGHT_CLEARS = 2
#: Where sight rays ended, kept on a finer grid than the cells (metres): the surfaces walls
#: and corners are told by (a wall is a line of them that no thing's footprint explains).
SURFACE_GRAIN = 0.1
#: A cell whose views (or a ray through it) leave less than this free on some side (metres,
#: from the body's front turned that way) is tight: a turn in place there sweeps the body's
#: corners into what stands by (on val 33 of 40 collisions were quarter turns begun 0.0-0.08 m
#: from a wall ahead or beside). A plan enters one only at TIGHT_COST more, or as its goal.
TIGHT_MARGIN = 0.1
TIGHT_COST = 0.5


def _edge(a: Cell, b: Cell) -> tuple[Cell, Cell]:
    return (a, b) if a <= b else (b, a)


def _grain(point: tuple[float, float]) -> Cell:
    return round(point[0] / SURFACE_GRAIN), round(point[1] / SURFACE_GRAIN)


class FreeSpaceBelief:
    """Which steps between neighbouring cells are free (True), blocked (False) or unknown."""

    def __init__(self) -> None:
        self.edges: dict[tuple[Cell, Cell], bool] = {}
        self.known: set[Cell] = set()
        self.seen: set[Cell] = set()  # cells some view's sight reached (or ended in)
        #: cells whose centre a sight ray ended close to: a wall or hull stands there
        self.occupied: set[Cell] = set()
        #: cells some sight ray ended in, anywhere: a surface stands in them, so what lies
        #: unseen beyond one is behind it (no frontier there). Kept for good: cleared by a
        #: look past the surface from afar, a cell flickered in and out of the frontiers as
        #: the robot came near and went back (val-targeted-search-019)
        self.hits: set[Cell] = set()
        self.walked: set[Cell] = set()  # cells a move started or ended on
        #: where sight rays ended, to SURFACE_GRAIN (keys: position / grain, rounded); a ray
        #: that later passes well short of its end through one clears it (a walker went on)
        self.surfaces: set[Cell] = set()
        #: how often sight cleared each cell of being occupied (see _clear)
        self.clears: Counter[Cell] = Counter()
        #: cells with under TIGHT_MARGIN free on some side (see TIGHT_MARGIN)
        self.tight: set[Cell] = set()

    def observe_sight(self, x: float, y: float, heading: float,
                      sight: Iterable[tuple[float, float]], step_length: float) -> None:
        """Mark the cells each ray of a view's sight crossed, and the one it ended in, as
        seen (no further than SIGHT_RANGE: farther, the views are not trusted to show small
        things)."""
        for bearing, distance in sight:
            reach = min(distance, SIGHT_RANGE)
            fx, fy = heading_vector(heading + bearing)
            for k in range(int(reach / SIGHT_STEP) + 1):
                along = min(k * SIGHT_STEP, reach)
                point = (x + fx * along, y + fy * along)
                cell = cell_of(*point, step_length)
                self.seen.add(cell)
                # a ray through a cell's middle, well short of its end: nothing stands there
                # now (a person who walked on, not a wall)
                if along < distance - CLEAR_SHORT:
                    grain = _grain(point)
                    # only through its middle: a ray grazing a wall leaves the wall alone
                    if math.dist(point, (grain[0] * SURFACE_GRAIN,
                                         grain[1] * SURFACE_GRAIN)) <= SURFACE_GRAIN / 3:
                        self.surfaces.discard(grain)
                    if math.dist(point, cell_position(cell, step_length)) <= OCCUPIED_GAP:
                        self._clear(cell)
            if distance < SIGHT_RANGE:
                end = (x + fx * distance, y + fy * distance)
                cell = cell_of(*end, step_length)
                self.hits.add(cell)
                self.surfaces.add(_grain(end))
                if math.dist(end, cell_position(cell, step_length)) <= OCCUPIED_GAP and \
                        cell not in self.walked:
                    self.occupied.add(cell)

    def _clear(self, cell: Cell) -> None:
        """A look through an occupied cell clears it, up to SIGHT_CLEARS times: a surface
        that one place's views see in a cell and another's see past (an obstacle by the
        cell's edge) flipped the route at each and sent the robot back and forth between
        the two for good (val-avoidance-007); then it stays occupied until walked on."""
        if cell in self.occupied and self.clears[cell] < SIGHT_CLEARS:
            self.occupied.discard(cell)
            self.clears[cell] += 1

    def sight_clear(self, a: tuple[float, float], b: tuple[float, float],
                    spare: float) -> bool:
        """Whether no surface a sight ray ended at stands on the straight line from ``a`` to
        ``b``, but for its last ``spare`` metres (the face of what stands at ``b``). A grain
        beside a sample counts too, so that a wall of diagonal grains lets no line through
        its corners."""
        length = math.dist(a, b)
        if length <= spare:
            return True
        samples = max(1, math.ceil((length - spare) / (SURFACE_GRAIN / 2)))
        for k in range(samples + 1):
            t = k * (length - spare) / samples / length
            gx, gy = _grain((a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t))
            if any((gx + dx, gy + dy) in self.surfaces
                   for dx, dy in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))):
                return False
        return True

    def set_edge(self, a: Cell, b: Cell, free: bool, *, force: bool = False) -> None:
        key = _edge(a, b)
        if not force and self.edges.get(key) is False and free:
            return  # a way seen or felt blocked stays blocked until a move proves otherwise
        self.edges[key] = free
        self.known.update((a, b))
        if force and free:  # a move made: both ends are ground the robot stood on
            self.walked.update((a, b))
            self.occupied.difference_update((a, b))

    def observe_ray(self, origin: Cell, quarter_heading: int, free_distance: float,
                    step_length: float, max_cells: int = RAY_CELLS) -> None:
        """A view along a quarter heading free for ``free_distance`` metres frees that many
        cells, then blocks one."""
        step = QUARTER_STEPS[quarter_heading]
        cell = origin
        for k in range(max_cells):
            nxt = (cell[0] + step[0], cell[1] + step[1])
            if (k + 1) * step_length <= free_distance + 1e-6:
                self.set_edge(cell, nxt, True)
            else:
                self.set_edge(cell, nxt, False)
                if free_distance - k * step_length < TIGHT_MARGIN:
                    self.tight.add(cell)  # arrived there, the nose is at what stands ahead
                return
            cell = nxt

    def is_free(self, a: Cell, b: Cell) -> bool | None:
        """True free, False blocked, None unknown."""
        return self.edges.get(_edge(a, b))

    def cost(self, a: Cell, b: Cell) -> float | None:
        """A known free step costs 1, an unknown one more (less into a cell a view saw
        clear), a blocked one, or an unknown one into a cell a wall was seen in, is none."""
        state = self.edges.get(_edge(a, b))
        if state is None:
            if b in self.occupied:
                return None
            return SEEN_COST if b in self.seen else UNKNOWN_COST
        return 1.0 if state else None

    def plan(self, start: Cell, goals: Iterable[Cell], limit: int = 20000) -> list[Cell] | None:
        """Cheapest 4-connected path from start to any goal cell (A*), or None."""
        goal_set = set(goals)
        if not goal_set:
            return None
        if start in goal_set:
            return [start]
        cells = self.known | goal_set | {start}
        xs = [c[0] for c in cells]
        ys = [c[1] for c in cells]
        box = (min(xs) - SEARCH_MARGIN, max(xs) + SEARCH_MARGIN,
               min(ys) - SEARCH_MARGIN, max(ys) + SEARCH_MARGIN)
        goal_list = list(goal_set)

        def heuristic(cell: Cell) -> float:
            return min(abs(cell[0] - g[0]) + abs(cell[1] - g[1]) for g in goal_list)

        frontier = [(heuristic(start), 0.0, start)]
        came: dict[Cell, Cell | None] = {start: None}
        best = {start: 0.0}
        while frontier and limit > 0:
            limit -= 1
            _, spent, cell = heapq.heappop(frontier)
            if cell in goal_set:
                path = [cell]
                while (parent := came[path[-1]]) is not None:
                    path.append(parent)
                return path[::-1]
            if spent > best.get(cell, math.inf):
                continue
            for dx, dy in _STEPS:
                nxt = (cell[0] + dx, cell[1] + dy)
                if not (box[0] <= nxt[0] <= box[1] and box[2] <= nxt[1] <= box[3]):
                    continue
                step_cost = self.cost(cell, nxt)
                if step_cost is None:
                    continue
                if nxt in self.tight and nxt not in goal_set:
                    step_cost += TIGHT_COST
                total = spent + step_cost
                if total < best.get(nxt, math.inf):
                    best[nxt] = total
                    came[nxt] = cell
                    heapq.heappush(frontier, (total + heuristic(nxt), total, nxt))
        return None
