"""What the dual map tells the decision center: a snapshot with queries.

A :class:`MapState` is taken after every map update. Its fields are plain data (they go into
the episode log); its methods answer what a decision center asks of a map (neighbours,
shortest paths, the frontier of unvisited places, routes over the free-space belief, cells
and positions), so that no decision center or baseline rebuilds a graph or keeps a grid of its
own, and "blocked" is interpreted here only.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import InitVar, dataclass
from enum import StrEnum

import networkx as nx

from brainnav.mapping.coordinates import Cell, cell_of, cell_position
from brainnav.mapping.free_space import SURFACE_GRAIN, FreeSpaceBelief
from brainnav.mapping.frontier import Frontier, frontiers
from brainnav.types import Direction, MacroAction, Pose, heading_of

ORIGIN = Pose(0.0, 0.0, 0.0)


class EdgeKind(StrEnum):
    """What a connection of the topological map rests on: a ``str`` enum, so logs and
    comparisons keep the plain words ("blocked") they had."""

    PERCEPTION = "perception"  # a view showed the way walkable for a whole step
    MOTION = "motion"  # the robot moved along it
    BLOCKED = "blocked"  # a view showed it blocked, or a move along it collided

    @property
    def passable(self) -> bool:
        return self is not EdgeKind.BLOCKED


@dataclass(frozen=True, slots=True)
class Candidate:
    """A place one step away in the direction of a view."""

    direction: Direction
    place: int
    heading: float  # absolute heading from the current place towards it
    walkable: bool
    free_distance: float
    visited: bool
    position: tuple[float, float] | None

    @property
    def commands(self) -> tuple[MacroAction, ...]:
        """The relative motion that reaches it: face its direction, then one step forward."""
        return (*self.direction.turns, MacroAction.FORWARD)


@dataclass(frozen=True, slots=True)
class PlaceInfo:
    id: int
    position: tuple[float, float] | None
    visited: bool


Edge = tuple[int, int, EdgeKind]


@dataclass(frozen=True)
class MapState:
    """A snapshot of the dual map after an update, for the decision center and the log.

    ``free_space`` is the map's live free-space belief (not a copy: a snapshot kept for later
    sees what the map has learned since); it is not a field, so logs and comparisons ignore it.
    """

    current: int
    heading: float
    candidates: tuple[Candidate, ...]
    places: tuple[PlaceInfo, ...]
    edges: tuple[Edge, ...]
    has_coordinates: bool
    has_topology: bool
    pose: Pose = ORIGIN  # the odometry pose the map was last updated at
    step_length: float = 0.5  # metres between neighbouring places (the coordinate map's cell)
    #: topological-only: (place, quarter heading, place that way leads to)
    ways: tuple[tuple[int, int, int], ...] = ()
    free_space: InitVar[FreeSpaceBelief | None] = None

    def __post_init__(self, free_space: FreeSpaceBelief | None) -> None:
        # kept beside the fields (frozen: written once, here)
        self.__dict__["_belief"] = FreeSpaceBelief() if free_space is None else free_space

    @property
    def _free_space(self) -> FreeSpaceBelief:
        belief: FreeSpaceBelief = self.__dict__["_belief"]
        return belief

    # -------------------------------------------------------------------------- places
    def candidate(self, place: int) -> Candidate | None:
        return next((c for c in self.candidates if c.place == place), None)

    def candidate_at(self, cell: Cell) -> Candidate | None:
        """The candidate standing on a coordinate-map cell, if any."""
        return next((c for c in self.candidates if c.position is not None
                     and self.cell_of(*c.position) == cell), None)

    def place(self, place: int) -> PlaceInfo | None:
        return self._places.get(place)

    def position(self, place: int) -> tuple[float, float] | None:
        info = self._places.get(place)
        return None if info is None else info.position

    def leg_heading(self, origin: int, target: int) -> float | None:
        """The absolute heading from one place to a neighbouring one: from their positions,
        or (with no coordinates) from the way the topological map remembers between them."""
        a, b = self.position(origin), self.position(target)
        if a is not None and b is not None:
            if math.dist(a, b) < 1e-6:
                return None
            return heading_of(b[0] - a[0], b[1] - a[1])
        for place, heading, to in self.ways:
            if (place, to) == (origin, target):
                return float(heading)
        return None

    @functools.cached_property
    def _places(self) -> dict[int, PlaceInfo]:
        return {p.id: p for p in self.places}

    # ---------------------------------------------------------------------- connections
    def edge_kind(self, a: int, b: int) -> EdgeKind | None:
        """What the connection between two places rests on; None if there is none."""
        return self._kinds.get(frozenset((a, b)))

    def is_blocked(self, a: int, b: int) -> bool:
        """Whether the map holds the way between two places blocked (seen or collided)."""
        return self.edge_kind(a, b) is EdgeKind.BLOCKED

    def navigable(self, candidate: Candidate) -> bool:
        """Walkable in its view, and not a way the robot collided on (or saw blocked)."""
        return candidate.walkable and not self.is_blocked(self.current, candidate.place)

    def neighbours(self, place: int) -> tuple[int, ...]:
        """Places connected with ``place`` by a passable connection, in id order."""
        graph = self.topology
        return tuple(graph.adj[place]) if place in graph else ()

    @functools.cached_property
    def _kinds(self) -> dict[frozenset[int], EdgeKind]:
        return {frozenset((a, b)): EdgeKind(kind) for a, b, kind in self.edges}

    @functools.cached_property
    def topology(self) -> nx.Graph[int]:
        """The topological map: places joined by passable connections (blocked ones left out).

        Edges go in sorted by their ends, so each place's neighbours come out in id order and
        breadth-first searches break ties by place id, whatever order the map logged them in.
        """
        graph: nx.Graph[int] = nx.Graph()
        graph.add_edges_from(sorted(
            (min(a, b), max(a, b)) for a, b, kind in self.edges if EdgeKind(kind).passable))
        return graph

    # --------------------------------------------------------------------------- paths
    def paths_from(self, origin: int) -> dict[int, tuple[int, ...]]:
        """A fewest-steps path (origin first) to every place reachable from ``origin`` over
        passable connections, in breadth-first order (nearest first; ties by place id)."""
        if origin not in self.topology:
            return {origin: (origin,)}
        paths = nx.single_source_shortest_path(self.topology, origin)
        return {place: tuple(path) for place, path in paths.items()}

    def shortest_path(self, origin: int, target: int) -> tuple[int, ...] | None:
        """The fewest-steps path from ``origin`` to ``target`` (both included), or None."""
        return self.paths_from(origin).get(target)

    def frontier(self) -> tuple[int, ...]:
        """Unvisited places reachable from the current one, nearest first: where exploring
        can go on (a candidate seen walkable but never stood on)."""
        visited = {p.id for p in self.places if p.visited}
        return tuple(p for p in self.paths_from(self.current) if p not in visited)

    def sight_frontiers(self) -> list[Frontier]:
        """Frontiers of what the views have seen, reachable from here, nearest first (none
        when the perceiver reports no sight): :mod:`brainnav.mapping.frontier`."""
        if not self._free_space.seen:
            return []
        return frontiers(self._free_space, self.cell_of(self.pose.x, self.pose.y))

    def connectivity_text(self) -> str:
        """The paper's map text: "Place 4 is connected with Places 6, 8"."""
        visited = {p.id for p in self.places if p.visited}
        return "\n".join(
            f"Place {p} is connected with Places {', '.join(map(str, self.neighbours(p)))}"
            for p in sorted(self.topology) if p in visited)

    # ---------------------------------------------------------------- cells and space
    def cell_of(self, x: float, y: float) -> Cell:
        """The coordinate-map cell of a position (odometry frame, metres)."""
        return cell_of(x, y, self.step_length)

    def cell_position(self, cell: Cell) -> tuple[float, float]:
        """The centre of a coordinate-map cell, in metres."""
        return cell_position(cell, self.step_length)

    def surface_points(self) -> tuple[tuple[float, float], ...]:
        """Where sight rays ended (walls, and things at camera height), to the belief's
        SURFACE_GRAIN, in a fixed order: which of them are walls is told by what no thing's
        footprint explains (rule_match.structure)."""
        grain = SURFACE_GRAIN
        return tuple((gx * grain, gy * grain) for gx, gy in sorted(self._free_space.surfaces))

    def sight_clear(self, a: tuple[float, float], b: tuple[float, float],
                    spare: float = 0.2) -> bool:
        """Whether the views saw no surface (a wall) on the straight line from ``a`` to
        ``b``, but for its last ``spare`` metres: from ``a``, a thing at ``b`` is at hand,
        not behind a wall."""
        return self._free_space.sight_clear(a, b, spare)

    def route(self, start: Cell, goals: Iterable[Cell]) -> list[Cell] | None:
        """The cheapest way over the free-space belief from ``start`` to any goal cell (A*;
        unknown ways cost more than known free ones, blocked ones are never taken)."""
        return self._free_space.plan(start, goals)

    def turns_tight(self, path: Sequence[Cell]) -> bool:
        """Whether a way turns in a tight cell past its first (free_space.TIGHT_MARGIN: a
        turn there sweeps the body into what stands by)."""
        tight = self._free_space.tight
        return any(b in tight and (b[0] - a[0], b[1] - a[1]) != (c[0] - b[0], c[1] - b[1])
                   for a, b, c in zip(path, path[1:], path[2:], strict=False))

    def is_free(self, a: Cell, b: Cell) -> bool | None:
        """The belief about one step between neighbouring cells: free, blocked or unknown."""
        return self._free_space.is_free(a, b)

    def path_open(self, path: Sequence[Cell]) -> bool:
        """Whether a route planned before may still be taken: no step of it is now held
        blocked, nor leads into a cell a surface was seen in."""
        return all(self._free_space.cost(a, b) is not None
                   for a, b in itertools.pairwise(path))
