"""The dual map: coordinate map + topological map, with switches to drop either.

- both (default): places are grid cells (loop closure); connections come from perception (a
  walkable view connects the place to that candidate) and from moves made; blocked ways are
  remembered. The free-space belief folds the connections and the views' free distances
  together on the grid (see :mod:`brainnav.mapping.free_space`).
- coordinate-only: places, positions and the free-space belief, but no remembered
  connectivity (so no backtracking paths).
- topological-only: a graph with no positions. Each place keeps the place it leads to in each
  of the four (odometry) quarter headings, and a move that arrived joins the two both ways, so
  walking back along a way returns to a known place and backtracking follows remembered
  headings; but an arrival by any other way is a new place, so loops never close.
- neither (``--without mapping``): only the current candidates exist, forgotten every step.
"""

from __future__ import annotations

from brainnav.mapping.coordinates import CoordinateMap, candidate_headings, neighbour, quarter
from brainnav.mapping.free_space import FreeSpaceBelief
from brainnav.mapping.state import Candidate, Edge, EdgeKind, MapState, PlaceInfo
from brainnav.types import Perception, Pose


class DualMap:
    """The Parietal Spatial Builder."""

    def __init__(self, step_length: float = 0.5, use_coordinates: bool = True,
                 use_topology: bool = True) -> None:
        self.step_length = step_length
        self.use_coordinates = use_coordinates
        self.use_topology = use_topology
        self.coordinates = CoordinateMap(step_length)
        self.free_space = FreeSpaceBelief()
        self._next_id = 0
        self._current: int | None = None
        self._pending: int | None = None  # place a successful move arrived at (no coordinates)
        self._candidates: tuple[Candidate, ...] = ()
        self._heading = 0.0
        self._pose = Pose(0.0, 0.0, 0.0)
        self._places: dict[int, PlaceInfo] = {}  # kept current, so a snapshot is a cheap copy
        self._edges: dict[tuple[int, int], Edge] = {}  # one entry per pair of places
        self._collided: set[tuple[int, int]] = set()  # ways a move along collided
        self._learned: dict[tuple[int, int], EdgeKind] = {}  # edges already in the belief
        # topological-only: (place, quarter heading) -> the place that way leads to
        self._ways: dict[tuple[int, int], int] = {}

    # --------------------------------------------------------------------------- ids
    def _new_id(self) -> int:
        self._next_id += 1
        return self._next_id - 1

    def _place_for(self, pose: Pose, heading: float | None = None) -> int:
        if self.use_coordinates:
            cell = self.coordinates.cell_of(pose.x, pose.y)
            if heading is not None:
                cell = neighbour(cell, heading)
            place, created = self.coordinates.place_at(cell, self._next_id)
            if created:
                self._next_id += 1
            return place
        if heading is None or self._current is None or not self.use_topology:
            return self._new_id()
        way = (self._current, quarter(heading))
        if way not in self._ways:
            self._ways[way] = self._new_id()
        return self._ways[way]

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
                self._connect(current, place,
                              EdgeKind.PERCEPTION if view.walkable else EdgeKind.BLOCKED)
            candidates.append(Candidate(view.direction, place, heading, view.walkable,
                                        view.free_distance, node.visited, self.position(place)))
        self._candidates = tuple(candidates)
        if self.use_coordinates:
            self._learn(pose, perception)
        return self.state()

    def _node(self, place: int) -> PlaceInfo:
        if place not in self._places:
            self._places[place] = PlaceInfo(place, self.position(place), False)
        return self._places[place]

    def _visit(self, place: int) -> None:
        self._places[place] = PlaceInfo(place, self.position(place), True)

    def _connect(self, a: int, b: int, kind: EdgeKind, collision: bool = False) -> None:
        """Latest evidence wins, except that seeing a way open neither downgrades a move made
        along it nor reopens a way the body collided on (the rays can miss what the body hits)."""
        key = (a, b) if (a, b) in self._edges or (b, a) not in self._edges else (b, a)
        existing = self._edges.get(key)
        if existing is not None and kind is not EdgeKind.MOTION and (
                key in self._collided or (kind is EdgeKind.PERCEPTION
                                          and existing[2] is EdgeKind.MOTION)):
            return
        if collision:
            self._collided.add(key)
        else:
            self._collided.discard(key)
        self._edges[key] = (*key, kind)

    def _learn(self, pose: Pose, perception: Perception) -> None:
        """Fold the connections that changed and the views' free distances into the belief."""
        for key, (a, b, kind) in self._edges.items():
            if self._learned.get(key) is kind:
                continue
            self._learned[key] = kind
            ca, cb = self.coordinates.cell(a), self.coordinates.cell(b)
            if ca is not None and cb is not None:
                self.free_space.set_edge(ca, cb, kind.passable, force=kind is EdgeKind.MOTION)
        here = self.coordinates.cell_of(pose.x, pose.y)
        for view in perception.views:
            self.free_space.observe_ray(here, quarter(view.heading), view.free_distance,
                                        self.step_length)
            self.free_space.observe_sight(pose.x, pose.y, view.heading, view.sight,
                                          self.step_length)

    def record_move(self, origin: int, target: int, arrived: bool) -> None:
        """Tell the map how a move from ``origin`` towards ``target`` went."""
        if self.use_topology:
            self._node(target)
            self._connect(origin, target, EdgeKind.MOTION if arrived else EdgeKind.BLOCKED,
                          collision=not arrived)
        if arrived and not self.use_coordinates:
            self._pending = target
            heading = self._way_heading(origin, target)
            if heading is not None:  # the way back from there leads here
                self._ways[(target, (heading + 180) % 360)] = origin

    def _way_heading(self, origin: int, target: int) -> int | None:
        """The quarter heading that leads from ``origin`` to ``target`` (topological-only)."""
        return next((q for (place, q), to in self._ways.items()
                     if place == origin and to == target), None)

    def forget(self) -> None:
        """Drop everything between steps (the ``--without mapping`` ablation)."""
        self._places.clear()
        self._edges.clear()
        self._collided.clear()
        self._learned.clear()
        self._ways.clear()
        self.coordinates = CoordinateMap(self.step_length)
        self.free_space = FreeSpaceBelief()

    # ----------------------------------------------------------------------- queries
    def state(self) -> MapState:
        assert self._current is not None, "update() the map before asking for its state"
        return MapState(current=self._current, heading=self._heading,
                        candidates=self._candidates, places=tuple(self._places.values()),
                        edges=tuple(self._edges.values()),
                        has_coordinates=self.use_coordinates, has_topology=self.use_topology,
                        pose=self._pose, step_length=self.step_length,
                        ways=tuple((p, q, to) for (p, q), to in self._ways.items()),
                        free_space=self.free_space)
