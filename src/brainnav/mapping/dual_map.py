"""The dual map: coordinate map + topological map (networkx), with switches to drop either.

- both (default): places are grid cells (loop closure); edges come from perception (a walkable
  view connects the place to that candidate) and from moves made; blocked ways are remembered.
- coordinate-only: places and positions, no remembered connectivity (only what the current
  views say); paths are planned over the grid of known places.
- topological-only: a graph with no positions, as in the paper's own code: every arrival
  somewhere new is a new place, so loops never close.
- neither (``--without mapping``): only the current candidates exist, forgotten every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx

from brainnav.mapping.coordinates import CoordinateMap, candidate_headings, heading_between
from brainnav.types import Direction, Perception, Pose

ORIGIN = Pose(0.0, 0.0, 0.0)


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


@dataclass(frozen=True, slots=True)
class PlaceInfo:
    id: int
    position: tuple[float, float] | None
    visited: bool


@dataclass(frozen=True, slots=True)
class MapState:
    """A snapshot of the dual map after an update, for the decision centre and the log."""

    current: int
    heading: float
    candidates: tuple[Candidate, ...]
    places: tuple[PlaceInfo, ...]
    edges: tuple[tuple[int, int, str], ...]
    has_coordinates: bool
    has_topology: bool
    pose: Pose = ORIGIN  # the odometry pose the map was last updated at

    def candidate(self, place: int) -> Candidate | None:
        return next((c for c in self.candidates if c.place == place), None)

    def connectivity_text(self) -> str:
        """The paper's map text: "Place 4 is connected with Places 6, 8"."""
        neighbours: dict[int, list[int]] = {}
        for a, b, kind in self.edges:
            if kind == "blocked":
                continue
            neighbours.setdefault(a, []).append(b)
            neighbours.setdefault(b, []).append(a)
        lines = [f"Place {p} is connected with Places {', '.join(map(str, sorted(set(n))))}"
                 for p, n in sorted(neighbours.items()) if any(i.id == p and i.visited
                                                                 for i in self.places)]
        return "\n".join(lines)


class DualMap:
    """The Parietal Spatial Builder."""

    def __init__(self, step_length: float = 0.5, use_coordinates: bool = True,
                 use_topology: bool = True) -> None:
        self.step_length = step_length
        self.use_coordinates = use_coordinates
        self.use_topology = use_topology
        self.coordinates = CoordinateMap(step_length)
        self.graph: nx.Graph = nx.Graph()
        self._next_id = 0
        self._current: int | None = None
        self._pending: int | None = None  # place a successful move arrived at (no coordinates)
        self._candidates: tuple[Candidate, ...] = ()
        self._heading = 0.0
        self._pose = Pose(0.0, 0.0, 0.0)
        self._places: dict[int, PlaceInfo] = {}  # the graph's nodes as snapshots take them
        self._edges: dict[tuple[int, int], tuple[int, int, str]] = {}

    # --------------------------------------------------------------------------- ids
    def _new_id(self) -> int:
        self._next_id += 1
        return self._next_id - 1

    def _place_for(self, pose: Pose, heading: float | None = None) -> int:
        if self.use_coordinates:
            cell = self.coordinates.cell_of(pose)
            if heading is not None:
                cell = self.coordinates.neighbour(cell, heading)
            place, created = self.coordinates.place_at(cell, self._next_id)
            if created:
                self._next_id += 1
            return place
        return self._new_id()

    def place_for_cell(self, cell: tuple[int, int]) -> int:
        """The place at a coordinate-map cell, created if new (experience replay needs it)."""
        place, created = self.coordinates.place_at(cell, self._next_id)
        if created:
            self._next_id += 1
        self._node(place)
        return place

    def position(self, place: int) -> tuple[float, float] | None:
        return self.coordinates.position(place) if self.use_coordinates else None

    # ------------------------------------------------------------------------ update
    def update(self, pose: Pose, perception: Perception) -> MapState:
        """Locate the robot, create its four candidates and connect what perception allows."""
        if self.use_coordinates:
            current = self._place_for(pose)
        elif self._pending is not None:
            current = self._pending
        elif self._current is None or not self.use_topology:
            current = self._new_id()
        else:
            current = self._current  # the last move failed: still where we were
        self._pending = None
        self._current = current
        self._heading = pose.heading
        self._pose = pose
        self._visit(current)
        candidates = []
        for view, heading in zip(perception.views, candidate_headings(pose.heading), strict=True):
            place = self._place_for(pose, heading)
            node = self._node(place)
            if self.use_topology:
                self._connect(current, place, "perception" if view.walkable else "blocked")
            candidates.append(Candidate(view.direction, place, heading, view.walkable,
                                        view.free_distance, bool(node.get("visited")),
                                        self.position(place)))
        self._candidates = tuple(candidates)
        return self.state()

    def _node(self, place: int) -> dict:
        if place not in self.graph:
            self.graph.add_node(place, visited=False, position=self.position(place))
            self._places[place] = PlaceInfo(place, self.position(place), False)
        return self.graph.nodes[place]

    def _visit(self, place: int) -> None:
        self._node(place)["visited"] = True
        self._places[place] = PlaceInfo(place, self.position(place), True)

    def _connect(self, a: int, b: int, kind: str, collision: bool = False) -> None:
        """Latest evidence wins, except that seeing a way open neither downgrades a move made
        along it nor reopens a way the body collided on (the rays can miss what the body hits)."""
        existing = self.graph.get_edge_data(a, b)
        if existing is not None and kind != "motion" and (
                existing.get("collision") or (kind == "perception"
                                              and existing["kind"] == "motion")):
            return
        self.graph.add_edge(a, b, kind=kind, collision=collision)
        key = (a, b) if (a, b) in self._edges or (b, a) not in self._edges else (b, a)
        self._edges[key] = (*key, kind)

    def record_move(self, origin: int, target: int, arrived: bool) -> None:
        """Tell the map how a move from ``origin`` towards ``target`` went."""
        if self.use_topology:
            self._node(target)
            self._connect(origin, target, "motion" if arrived else "blocked",
                          collision=not arrived)
        if arrived and not self.use_coordinates:
            self._pending = target

    def forget(self) -> None:
        """Drop everything between steps (the ``--without mapping`` ablation)."""
        self.graph.clear()
        self._places.clear()
        self._edges.clear()
        self.coordinates = CoordinateMap(self.step_length)

    # ----------------------------------------------------------------------- queries
    def walkable_graph(self) -> nx.Graph:
        if self.use_topology:
            return nx.subgraph_view(self.graph,
                                    filter_edge=lambda a, b: self.graph[a][b]["kind"] != "blocked")
        # coordinate-only: adjacent known places are assumed connected, except where a current
        # view says the way is blocked
        grid = nx.Graph()
        cells = {self.coordinates.cell(p): p for p in self.graph.nodes if
                 self.coordinates.cell(p) is not None}
        for (x, y), place in cells.items():
            for neighbour in ((x + 1, y), (x, y + 1)):
                if neighbour in cells:
                    grid.add_edge(place, cells[neighbour])
        for candidate in self._candidates:
            if not candidate.walkable and grid.has_edge(self._current, candidate.place):
                grid.remove_edge(self._current, candidate.place)
        return grid

    def shortest_path(self, origin: int, target: int) -> list[int] | None:
        """Fewest-steps path over walkable connections, or None."""
        graph = self.walkable_graph()
        if origin not in graph or target not in graph:
            return None
        try:
            return list(nx.shortest_path(graph, origin, target))
        except nx.NetworkXNoPath:
            return None

    def heading_between(self, a: int, b: int) -> float | None:
        ca, cb = self.coordinates.cell(a), self.coordinates.cell(b)
        if not self.use_coordinates or ca is None or cb is None:
            return None
        return heading_between(ca, cb)

    def state(self) -> MapState:
        assert self._current is not None, "update() the map before asking for its state"
        # kept up to date as places and connections change, so a snapshot is a cheap copy
        return MapState(current=self._current, heading=self._heading,
                        candidates=self._candidates, places=tuple(self._places.values()),
                        edges=tuple(self._edges.values()),
                        has_coordinates=self.use_coordinates, has_topology=self.use_topology,
                        pose=self._pose)
