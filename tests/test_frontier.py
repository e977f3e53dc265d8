"""Frontier search over the views' sight: what is marked seen, where the frontiers are, and
which one the rule brain heads for."""

from __future__ import annotations

import itertools
import math

import pytest

from brainnav.decision.rule_frontier import (
    FrontierSearch,
    _decisions,
    path_to_follow,
    places_by_cell,
)
from brainnav.mapping import DualMap
from brainnav.mapping.free_space import SIGHT_RANGE, FreeSpaceBelief
from brainnav.mapping.frontier import MIN_GAIN, frontiers, gain
from brainnav.types import Direction, Perception, Pose, ViewPerception


def _sight(distance: float, rays: int = 17) -> tuple[tuple[float, float], ...]:
    return tuple((-35.5 + 71.0 * i / (rays - 1), distance) for i in range(rays))


def _views(distances: tuple[float, float, float, float], heading: float = 0.0,
           sight: tuple[float, ...] | None = None) -> Perception:
    """Four views, front/right/back/left, each free to its distance and seeing as far (or
    as far as ``sight`` says: inf, nothing in sight)."""
    seen = sight or distances
    return Perception(tuple(
        ViewPerception(Direction(i), heading + 90.0 * i, (), d >= 0.5, d, sight=_sight(s))
        for i, (d, s) in enumerate(zip(distances, seen, strict=True))))


def test_sight_marks_the_cells_its_rays_cross_up_to_the_range() -> None:
    belief = FreeSpaceBelief()
    belief.observe_sight(0.0, 0.0, 0.0, ((0.0, 1.2),), 0.5)
    assert belief.seen == {(0, 0), (0, 1), (0, 2)}  # 0, 0.2 ... 1.2 m along +y
    far = FreeSpaceBelief()
    far.observe_sight(0.0, 0.0, 90.0, ((0.0, math.inf),), 0.5)
    assert max(c[0] for c in far.seen) == round(SIGHT_RANGE / 0.5)  # never beyond the range
    assert {c[1] for c in far.seen} == {0}


def test_the_end_of_what_was_seen_is_a_frontier() -> None:
    # open ahead as far as the views are trusted, blocked a step away to the sides and behind
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0.0, 0.0, 0.0), _views((3.0, 0.2, 0.2, 0.2),
                                                       sight=(math.inf, 0.2, 0.2, 0.2)))
    found = state.sight_frontiers()
    assert found and all(f.path[0] == (0, 0) for f in found)
    assert any(f.cell[1] >= 5 for f in found)  # out at the end of the seen cone
    for frontier in found:
        assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1
                   for a, b in itertools.pairwise(frontier.path))
        assert frontier.gain == gain(spatial.free_space, frontier.cell) >= MIN_GAIN
        # nothing is planned through the ways the views saw blocked
        assert frontier.path[1] == (0, 1)


def test_a_wall_seen_is_not_planned_through() -> None:
    spatial = DualMap(step_length=0.5)
    spatial.update(Pose(0.0, 0.0, 0.0), _views((0.2, 0.2, 0.2, 0.2), sight=(1.0, 9, 9, 9)))
    belief = spatial.free_space
    assert (0, 2) in belief.occupied and (0, 2) in belief.seen  # the ray ended 1.0 m ahead
    assert belief.cost((0, 1), (0, 2)) is None  # unknown, but a wall stands there
    assert (5, 6) not in belief.seen
    assert belief.cost((5, 5), (5, 6)) == pytest.approx(1.4)  # unseen: the unknown cost
    # a later look straight through it (someone who stood there walked on) clears it
    spatial.update(Pose(0.0, 0.0, 0.0), _views((0.2, 0.2, 0.2, 0.2), sight=(3.0, 9, 9, 9)))
    assert (0, 2) not in belief.occupied and (0, 6) in belief.occupied
    belief.occupied.add((0, 2))
    # a move made through the cell proves it free
    belief.set_edge((0, 1), (0, 2), True, force=True)
    assert (0, 2) not in belief.occupied and belief.cost((0, 2), (0, 3)) is not None


def test_what_lies_beyond_a_wall_seen_is_no_frontier() -> None:
    # walls 2 m away all round: the unseen beyond them is behind a surface
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0.0, 0.0, 0.0), _views((2.0, 2.0, 2.0, 2.0)))
    belief = spatial.free_space
    assert {(0, 4), (4, 0), (0, -4), (-4, 0)} <= belief.hits
    assert state.sight_frontiers() == []
    # once a surface, always a surface: a look past it from elsewhere does not make a
    # frontier of it again (it flickered as the robot came and went)
    state = spatial.update(Pose(0.0, 0.0, 0.0), _views((2.0, 2.0, 2.0, 2.0),
                                                       sight=(math.inf, 2.0, 2.0, 2.0)))
    assert (0, 4) in belief.hits
    found = state.sight_frontiers()
    assert found and all(f.cell not in belief.hits and f.cell[1] > 2 for f in found)


def test_nothing_left_unseen_means_no_frontier() -> None:
    belief = FreeSpaceBelief()
    belief.seen = {(i, j) for i in range(-70, 71) for j in range(-70, 71)}
    assert frontiers(belief, (0, 0)) == []
    # and without sight the map offers none, whatever it knows
    spatial = DualMap(step_length=0.5)
    blind = Perception(tuple(ViewPerception(Direction(i), 90.0 * i, (), True, 2.0)
                             for i in range(4)))
    assert spatial.update(Pose(0, 0, 0), blind).sight_frontiers() == []


def test_the_search_goes_the_way_the_words_point_and_keeps_its_choice() -> None:
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0.0, 0.0, 0.0), _views((2.0, 2.0, 2.0, 2.0),
                                                       sight=(math.inf,) * 4))

    def side(search: FrontierSearch) -> float:
        assert search.goal is not None
        x, y = state.cell_position(search.goal)
        return math.degrees(math.atan2(x, y)) % 360  # heading: clockwise from +y

    east, west = FrontierSearch(), FrontierSearch()
    assert east.step(state, towards=90.0) is not None
    assert west.step(state, towards=270.0) is not None
    assert abs(side(east) - 90.0) < 60.0 and abs(side(west) - 270.0) < 60.0
    # asked again from the same place without a side, it keeps the frontier it chose
    goal = east.goal
    assert east.step(state, towards=None) is not None and east.goal == goal


def test_the_way_back_over_visited_places_is_one_backtrack() -> None:
    spatial = DualMap(step_length=0.5)
    poses = [Pose(0.0, 0.0, 0.0), Pose(0.0, 0.5, 0.0), Pose(0.0, 1.0, 0.0)]
    previous = ahead = None
    for pose in poses:
        # a dead-end corridor northwards (free ahead until its end), open south of the start
        # the move that arrived here, as the agent tells the map
        if previous is not None and ahead is not None:
            spatial.record_move(previous, ahead, arrived=True)
        front = 0.2 if pose.y >= 1.0 else 1.0
        state = spatial.update(pose, _views((front, 0.2, 0.5 + pose.y + 2.0, 0.2)))
        previous = state.current
        ahead = state.candidates[0].place
    step = FrontierSearch().step(state, towards=None)
    assert step is not None and step.path[0] == state.current and len(step.path) == 3
    # with few steps left, only a frontier reachable in them is chosen (while one is)
    places = places_by_cell(state)
    costs = {f.cell: _decisions(f, places) for f in state.sight_frontiers()}
    low = min(costs.values())
    assert low < max(costs.values())
    search = FrontierSearch()
    assert search.step(state, towards=None, steps_left=low) is not None
    assert search.goal is not None and costs[search.goal] == low
    assert step.note.startswith("The nearest unseen space")


@pytest.mark.slow  # a MuJoCo world
@pytest.mark.parametrize("rays", [17])
def test_the_simulator_reports_sight_across_the_field_of_view(box_room, rays: int) -> None:
    from brainnav.scene.settings import SimConfig
    from brainnav.sim.world import SIGHT_RAYS, SimWorld

    with SimWorld(box_room, SimConfig(width=96, height=72), seed=0) as world:
        sight = world.sight(world.true_pose.heading)
    assert len(sight) == SIGHT_RAYS == rays
    bearings = [b for b, _ in sight]
    assert bearings[0] == pytest.approx(-35.5) and bearings[-1] == pytest.approx(35.5)
    # the box room's walls are 2 m away or so: every ray ends on something near
    assert all(0.5 < d < 4.0 for _, d in sight)


def test_a_way_planned_before_is_followed_on_while_open_and_not_much_longer() -> None:
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0.0, 0.0, 0.0), _views((3.0, 3.0, 3.0, 3.0),
                                                       sight=(math.inf,) * 4))
    before = ((-1, 0), (0, 0), (0, 1), (1, 1), (1, 2))  # planned a step ago, from (-1, 0)
    fresh = ((0, 0), (1, 0), (1, 1), (1, 2))  # as short, another way round
    assert path_to_follow(before, fresh, state) == before[1:]
    assert path_to_follow(((9, 9), (9, 8)), fresh, state) == fresh  # not on it any more
    longer = ((0, 0), (-1, 0), (-1, 1), (-1, 2), (0, 2), (1, 2), (1, 1))  # 3 steps more
    assert path_to_follow(longer, fresh, state) == fresh
    spatial.free_space.set_edge((0, 1), (1, 1), False)  # a step of it now blocked
    assert path_to_follow(before, fresh, state) == fresh


def test_the_search_does_not_go_straight_back_where_it_started_its_last_step() -> None:
    # a corridor open both ways as far as the views see: either end is as good
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0.0, 0.0, 0.0), _views((3.0, 0.2, 3.0, 0.2),
                                                       sight=(math.inf, 0.2, math.inf, 0.2)))
    ahead = FrontierSearch().step(state, towards=0.0)
    assert ahead is not None and ahead.place == state.candidates[0].place
    search = FrontierSearch()
    search.came_from = (0, 1)  # the last search step started from the cell ahead
    back = search.step(state, towards=0.0)
    assert back is not None and back.place == state.candidates[2].place
    assert search.came_from == (0, 0)


def test_the_view_gain_counts_what_a_look_would_show_not_what_lies_behind_a_wall() -> None:
    from brainnav.mapping.frontier import VIEW_CELLS, view_gain

    belief = FreeSpaceBelief()
    # a wide room of seen floor, walled at y = 4 (hits) but for a doorway at x = 0
    belief.seen.update((x, y) for x in range(-20, 21) for y in range(-8, 4))
    wall = {(x, 4) for x in range(-VIEW_CELLS - 4, VIEW_CELLS + 5) if x != 0}
    belief.seen.update(wall)
    belief.hits.update(wall)
    by_the_door, by_the_wall = (0, 3), (3, 3)
    # the square gain counts the unseen cells beyond the wall the same from either cell
    assert abs(gain(belief, by_the_door) - gain(belief, by_the_wall)) <= 1
    # a look from the doorway crosses into the room beyond; beside the wall it sees less
    assert view_gain(belief, by_the_door) > 3 * view_gain(belief, by_the_wall)
    # all seen around: nothing to gain
    belief.seen.update((x, y) for x in range(-20, 21) for y in range(-20, 21))
    assert view_gain(belief, by_the_door) == 0
