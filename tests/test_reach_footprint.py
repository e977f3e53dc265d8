"""Reaching a thing as the success test judges it (issue 24, item 2): by the nearest point of
the floor it covers, where memory knows that, but never through a wall the views saw, nor
from behind the wall a door or a window hangs on."""

from __future__ import annotations

import math

import pytest

from brainnav.decision.rule_match import footprint_distance, remembered_distance
from brainnav.decision.rule_moves import Moves
from brainnav.mapping import MapState
from brainnav.mapping.free_space import FreeSpaceBelief
from brainnav.memory import RememberedObject
from brainnav.memory.hippocampus import footprint_nearest
from brainnav.types import Footprint

Point = tuple[float, float]


def _thing(category: str, centre: Point, seen_at: Point, width: float, depth: float,
           facing: float = 0.0) -> RememberedObject:
    """A remembered thing whose footprint stands at ``centre``, seen at ``seen_at`` (a
    point of the face the views saw)."""
    return RememberedObject(category, None, None, seen_at, 0, 0.0, None, 0,
                            footprint=Footprint(width, depth, facing), centre=centre)


def _map(surfaces: tuple[Point, ...] = ()) -> MapState:
    belief = FreeSpaceBelief()
    belief.surfaces = {(round(x / 0.1), round(y / 0.1)) for x, y in surfaces}
    return MapState(current=0, heading=0.0, candidates=(), places=(), edges=(),
                    has_coordinates=True, has_topology=True, free_space=belief)


def _wall(y: float, x0: float, x1: float) -> tuple[Point, ...]:
    """Surface points every 0.1 m along y = ``y`` from x0 to x1."""
    return tuple((x0 + 0.1 * i, y) for i in range(round((x1 - x0) / 0.1) + 1))


@pytest.mark.parametrize("facing", [0.0, 30.0, 90.0, 200.0])
def test_the_nearest_point_of_a_footprint_lies_on_it_and_is_nearest(facing: float) -> None:
    footprint = Footprint(1.6, 0.1, facing)
    centre = (2.0, 3.0)
    for point in [(5.0, 3.0), (2.0, -1.0), (0.0, 0.0), (2.01, 3.0)]:
        near = footprint_nearest(point, centre, footprint)
        # on the rectangle: no farther from its centre than a half diagonal
        assert math.dist(near, centre) <= math.hypot(0.8, 0.05) + 1e-9
        # nearer than any of a ring of its boundary points
        ring = [footprint_nearest((centre[0] + 9 * math.cos(a / 10), centre[1]
                                   + 9 * math.sin(a / 10)), centre, footprint)
                for a in range(63)]
        assert all(math.dist(point, near) <= math.dist(point, r) + 1e-9 for r in ring)
    assert footprint_nearest(centre, centre, footprint) == centre  # inside: itself


def test_a_door_seen_from_the_corridor_is_not_near_from_the_room_behind_its_wall() -> None:
    # a door 1 m wide on the corridor's side (y < 0) of the wall at y = 0.1, seen from
    # the corridor: its face at y = -0.05
    door = _thing("door", (0.0, 0.0), (0.1, -0.05), width=1.0, depth=0.1)
    assert door.behind((0.2, 0.6))  # in the room, 0.55 m from its far face
    assert not door.behind((0.2, -0.6))  # in the corridor
    state = _map(_wall(0.15, -2.0, 2.0))
    assert remembered_distance(door, (0.2, 0.6), state) == math.inf
    assert remembered_distance(door, (0.2, -0.6), state) == pytest.approx(0.55)
    # a sofa is no wall fitting: its far side may be stood by
    sofa = _thing("sofa", (0.0, 0.0), (0.0, -0.45), width=1.8, depth=0.9)
    assert not sofa.behind((0.0, 0.9))


def test_a_wall_the_views_saw_in_between_keeps_a_thing_from_counting_as_near() -> None:
    # a sofa 0.7 m away, but on the far side of the corridor's wall at y = 0
    sofa = _thing("sofa", (0.5, -1.4), (0.9, -1.0), width=0.85, depth=1.8)
    here = (0.45, 0.24)
    assert footprint_distance(sofa, here, _map()) == pytest.approx(0.74, abs=0.01)
    walled = _map(_wall(0.0, -1.0, 2.0))
    assert footprint_distance(sofa, here, walled) is None
    # then it is as far as the point it was seen at
    assert remembered_distance(sofa, here, walled) == pytest.approx(math.dist(here, (0.9, -1.0)))


def test_the_sight_line_leaves_the_face_of_what_stands_at_its_end_alone() -> None:
    belief = FreeSpaceBelief()
    belief.surfaces = {(0, 20)}  # the thing's own face, at (0, 2)
    assert belief.sight_clear((0.0, 0.0), (0.0, 2.0), spare=0.2)
    belief.surfaces.add((0, 10))  # something at (0, 1), on the way
    assert not belief.sight_clear((0.0, 0.0), (0.0, 2.0), spare=0.2)
    # a wall of diagonal grains lets no line slip through its corners
    belief.surfaces = {(i, i) for i in range(-5, 6)}
    assert not belief.sight_clear((-0.3, 0.3), (0.3, -0.3), spare=0.0)


def test_the_cells_to_stand_on_run_along_a_long_window_but_not_behind_its_wall() -> None:
    # a 2 m window on the wall at y = 2.05 (the room below it), seen near its middle
    window = _thing("window", (0.0, 2.0), (0.05, 1.95), width=2.0, depth=0.1)
    state = _map(_wall(2.1, -3.0, 3.0))
    moves = Moves(lambda *a: None, 0.75, 0.4)  # type: ignore[arg-type, return-value]
    cells = moves.goal_cells((0.05, 1.95), state, False, window)
    positions = [state.cell_position(c) for c in cells]
    # by the window's end, 1 m from where it was seen: near enough for the success test
    assert (1.0, 1.5) in positions
    assert all(y < 2.05 for _, y in positions)  # none behind the wall
    # without its footprint, only by the point it was seen at
    bare = RememberedObject("window", None, None, (0.05, 1.95), 0, 0.0, None, 0)
    assert (1.0, 1.5) not in [state.cell_position(c) for c in
                              moves.goal_cells((0.05, 1.95), state, False, bare)]
