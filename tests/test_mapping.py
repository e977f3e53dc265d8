from __future__ import annotations

import dataclasses
import json

import pytest

from brainnav.mapping import DualMap, EdgeKind, MapState
from brainnav.mapping.coordinates import candidate_headings, quarter
from brainnav.mapping.free_space import SIGHT_CLEARS, FreeSpaceBelief
from brainnav.types import Direction, MacroAction, Perception, Pose, ViewPerception


def views(*walkable: bool, free: float = 2.0) -> Perception:
    return Perception(tuple(ViewPerception(Direction(i), 90.0 * i, (), w, free if w else 0.1)
                            for i, w in enumerate(walkable)))


def test_candidate_heading_formula() -> None:
    # theta_i = (theta + 90 i) mod 360
    assert candidate_headings(0) == (0, 90, 180, 270)
    assert candidate_headings(270) == (270, 0, 90, 180)
    assert candidate_headings(93.0) == (93, 183, 273, 3)
    assert quarter(93.0) == 90 and quarter(359) == 0


def test_candidates_sit_one_step_away_in_each_view_direction() -> None:
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0.0, 0.0, 90.0), views(True, True, True, True))
    positions = {c.direction: c.position for c in state.candidates}
    # facing +x: front is +x, right is -y, back is -x, left is +y
    assert positions[Direction.FRONT] == pytest.approx((0.5, 0.0))
    assert positions[Direction.RIGHT] == pytest.approx((0.0, -0.5))
    assert positions[Direction.BACK] == pytest.approx((-0.5, 0.0))
    assert positions[Direction.LEFT] == pytest.approx((0.0, 0.5))
    assert [c.heading for c in state.candidates] == [90, 180, 270, 0]
    # ids grow as places are discovered: the current place 0, then its four candidates
    assert state.current == 0 and sorted(c.place for c in state.candidates) == [1, 2, 3, 4]


def test_loop_closure_same_position_same_place() -> None:
    spatial = DualMap(step_length=0.5)
    first = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    ahead = first.candidates[0].place
    spatial.record_move(first.current, ahead, arrived=True)
    there = spatial.update(Pose(0.02, 0.49, 0), views(True, True, True, True))  # a little drift
    assert there.current == ahead
    back = next(c for c in there.candidates if c.direction is Direction.BACK)
    assert back.place == first.current and back.visited
    # walking round a square comes back to the very first place
    spatial.update(Pose(0.5, 0.5, 90), views(True, True, True, True))
    spatial.update(Pose(0.5, 0.0, 180), views(True, True, True, True))
    home = spatial.update(Pose(0.0, 0.0, 270), views(True, True, True, True))
    assert home.current == first.current
    assert len({p.id for p in home.places}) == len(home.places)


def test_topology_records_perception_moves_and_blocks() -> None:
    spatial = DualMap(step_length=0.5)
    state = spatial.update(Pose(0, 0, 0), views(True, False, True, True))
    kinds = {(a, b): kind for a, b, kind in state.edges}
    assert kinds[(0, 1)] is EdgeKind.PERCEPTION and kinds[(0, 2)] is EdgeKind.BLOCKED
    assert kinds[(0, 2)] == "blocked" and json.dumps(kinds[(0, 2)]) == '"blocked"'  # as logged
    spatial.record_move(0, 1, arrived=True)
    spatial.record_move(0, 3, arrived=False)  # bumped into something perception missed
    state = spatial.update(Pose(0, 0, 0), views(True, False, True, True))
    kinds = {(a, b): kind for a, b, kind in state.edges}
    assert kinds[(0, 1)] == "motion"  # a move made is not downgraded by a later look
    assert kinds[(0, 3)] == "blocked"  # and a collision is not reopened by a look
    assert "Place 0 is connected with Places 1, 4" in state.connectivity_text()
    assert state.shortest_path(0, 3) is None and state.is_blocked(3, 0)
    assert state.neighbours(0) == (1, 4) and state.edge_kind(1, 0) is EdgeKind.MOTION
    # the collided way is walkable in its view, but not navigable
    right = next(c for c in state.candidates if c.place == 3)
    assert right.walkable and not state.navigable(right)


def test_topological_only_never_closes_loops() -> None:
    spatial = DualMap(step_length=0.5, use_coordinates=False)
    first = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    assert all(c.position is None for c in first.candidates)
    spatial.record_move(first.current, first.candidates[0].place, arrived=True)
    second = spatial.update(Pose(0, 0.5, 0), views(True, True, True, True))
    assert second.current == first.candidates[0].place
    spatial.update(Pose(0, 0, 180), views(True, True, True, True))  # failed to move: stays
    third = spatial.update(Pose(0, 0, 180), views(True, True, True, True))
    assert third.current == second.current


def _walk(spatial: DualMap, state: MapState, direction: Direction, pose: Pose) -> MapState:
    """Move to the candidate in ``direction`` and look round at ``pose``."""
    target = next(c for c in state.candidates if c.direction is direction).place
    spatial.record_move(state.current, target, arrived=True)
    return spatial.update(pose, views(True, True, True, True))


def test_topological_only_knows_the_way_back_but_not_a_loop() -> None:
    spatial = DualMap(step_length=0.5, use_coordinates=False)
    start = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    ahead = _walk(spatial, start, Direction.FRONT, Pose(0, 0.5, 0))
    # the way it came by leads back to the start: a known, visited place
    back = next(c for c in ahead.candidates if c.direction is Direction.BACK)
    assert back.place == start.current and back.visited
    # facing the other way, the same way back is now in front, with the same id
    turned = spatial.update(Pose(0, 0.5, 180), views(True, True, True, True))
    assert turned.current == ahead.current
    assert next(c for c in turned.candidates if c.direction is Direction.FRONT).place \
        == start.current
    home = _walk(spatial, turned, Direction.FRONT, Pose(0, 0, 180))
    assert home.current == start.current
    # the start's other ways keep their ids (no new place per look)
    assert {c.place for c in home.candidates} == {c.place for c in start.candidates}
    # round a square the other way: every arrival by a new way is a new place (no loop closure)
    state = home
    for direction, pose in ((Direction.LEFT, Pose(0.5, 0, 90)),
                            (Direction.LEFT, Pose(0.5, 0.5, 0)),
                            (Direction.LEFT, Pose(0, 0.5, 270))):
        state = _walk(spatial, state, direction, pose)
    assert state.current != ahead.current
    assert state.leg_heading(state.current, start.current) is None


def test_topological_only_backtracks_by_remembered_headings() -> None:
    spatial = DualMap(step_length=0.5, use_coordinates=False)
    start = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    ahead = _walk(spatial, start, Direction.FRONT, Pose(0, 0.5, 0))
    right = _walk(spatial, ahead, Direction.RIGHT, Pose(0.5, 0.5, 90))
    path = right.shortest_path(right.current, start.current)
    assert path == (right.current, ahead.current, start.current)
    assert right.leg_heading(right.current, ahead.current) == 270.0
    assert right.leg_heading(ahead.current, start.current) == 180.0
    # an unvisited way seen from a place walked through is a frontier it can reach
    assert set(right.frontier()) >= {c.place for c in start.candidates
                                     if c.direction is Direction.LEFT}


def test_without_mapping_nothing_is_remembered_between_steps() -> None:
    spatial = DualMap(step_length=0.5, use_coordinates=False, use_topology=False)
    start = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    target = start.candidates[0].place
    spatial.record_move(start.current, target, arrived=True)
    spatial.forget()
    ahead = spatial.update(Pose(0, 0.5, 0), views(True, True, True, True))
    assert not any(c.visited for c in ahead.candidates) and ahead.ways == ()


def test_coordinate_only_has_no_remembered_connectivity() -> None:
    spatial = DualMap(step_length=0.5, use_topology=False)
    state = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    assert state.edges == () and state.frontier() == ()
    assert state.shortest_path(state.current, state.candidates[0].place) is None
    # routes are still planned over the free-space belief the views give
    assert state.route((0, 0), {(0, 3)}) == [(0, 0), (0, 1), (0, 2), (0, 3)]


def _ring() -> tuple[DualMap, MapState]:
    """A 3 x 3 square ring of places walked clockwise from (0, 0): the last place is (0.5, 0),
    next to the start."""
    spatial = DualMap(step_length=0.5)
    poses = [Pose(0, 0, 0), Pose(0, 0.5, 0), Pose(0, 1.0, 90), Pose(0.5, 1.0, 90),
             Pose(1.0, 1.0, 180), Pose(1.0, 0.5, 180), Pose(1.0, 0.0, 270), Pose(0.5, 0.0, 270)]
    previous = None
    for pose in poses:
        state = spatial.update(pose, views(True, True, True, True))
        if previous is not None:
            spatial.record_move(previous, state.current, arrived=True)
        previous = state.current
    return spatial, state


def test_the_map_answers_shortest_paths_neighbours_and_its_frontier() -> None:
    _, state = _ring()
    assert state.cell_of(*state.pose.position) == (1, 0)
    # back to the start is one step, not the seven walked
    assert state.shortest_path(state.current, 0) == (state.current, 0)
    paths = state.paths_from(state.current)
    assert all(path[0] == state.current and path[-1] == place for place, path in paths.items())
    start = state.place(0)
    assert start is not None and start.visited and state.position(0) == (0.0, 0.0)
    # every path is a fewest-steps one: as long as the grid distance between its ends
    for place, path in paths.items():
        there, here = state.position(place), state.pose
        assert len(path) - 1 == round((abs(there[0] - here.x) + abs(there[1] - here.y)) / 0.5)
    # the frontier: unvisited places only, nearest first
    visited = {p.id for p in state.places if p.visited}
    assert state.frontier() and not visited & set(state.frontier())
    lengths = [len(paths[p]) for p in state.frontier()]
    assert lengths == sorted(lengths)


def test_cells_and_positions_convert_with_the_step_length() -> None:
    spatial = DualMap(step_length=0.25)
    state = spatial.update(Pose(0.26, -0.49, 0), views(True, True, True, True))
    assert state.step_length == 0.25
    assert state.cell_of(0.26, -0.49) == (1, -2)
    assert state.cell_position((1, -2)) == pytest.approx((0.25, -0.5))
    front = state.candidate_at((1, -1))
    assert front is not None and front.direction is Direction.FRONT
    assert front.commands == (MacroAction.FORWARD,)
    assert state.candidate_at((5, 5)) is None


def test_the_free_space_belief_folds_views_and_moves() -> None:
    spatial = DualMap(step_length=0.5)
    # the front view is free for 1.2 m: two cells ahead free, the third blocked
    seen = Perception(tuple(ViewPerception(Direction(i), 90.0 * i, (), i == 0,
                                           1.2 if i == 0 else 0.1) for i in range(4)))
    state = spatial.update(Pose(0, 0, 0), seen)
    assert state.is_free((0, 0), (0, 1)) and state.is_free((0, 1), (0, 2))
    assert state.is_free((0, 2), (0, 3)) is False and state.is_free((0, 0), (1, 0)) is False
    assert state.is_free((5, 5), (5, 6)) is None  # never seen
    assert state.route((0, 0), {(0, 3)}) is not None  # round the blocked step, through unknown
    # a move made along a way the views held blocked proves it free
    spatial.record_move(state.current, state.candidates[1].place, arrived=True)
    state = spatial.update(Pose(0.5, 0, 90), views(True, True, True, True))
    assert state.is_free((0, 0), (1, 0)) and state.edge_kind(0, 2) is EdgeKind.MOTION


def test_a_cell_the_views_keep_disagreeing_about_stays_occupied_until_walked_on() -> None:
    belief = FreeSpaceBelief()
    ends_in = [(0.0, 1.0)]  # heading 0 looks along +y: a ray ending at cell (0, 2)'s centre
    passes = [(0.0, 3.0)]  # ... and one looking past it
    belief.observe_sight(0.0, 0.0, 0.0, ends_in, 0.5)
    assert (0, 2) in belief.occupied
    for _ in range(SIGHT_CLEARS):  # a person stood there and walked on: cleared
        belief.observe_sight(0.0, 0.0, 0.0, passes, 0.5)
        assert (0, 2) not in belief.occupied
        belief.observe_sight(0.0, 0.0, 0.0, ends_in, 0.5)
    belief.observe_sight(0.0, 0.0, 0.0, passes, 0.5)
    assert (0, 2) in belief.occupied  # flipping: it stays, so routes stop flipping too
    belief.set_edge((0, 1), (0, 2), True, force=True)  # a move onto it proves it free
    assert (0, 2) not in belief.occupied


def test_a_snapshot_logs_only_its_fields() -> None:
    _, state = _ring()
    names = [f.name for f in dataclasses.fields(state)]
    assert names == ["current", "heading", "candidates", "places", "edges", "has_coordinates",
                     "has_topology", "pose", "step_length", "ways"]
    assert state == dataclasses.replace(state)  # the belief is not compared


def test_a_cell_that_leaves_the_nose_at_a_wall_is_planned_round_unless_it_is_the_goal() -> None:
    # a view along +x (heading 90) free for 0.55 m: the next cell frees with 0.05 m to spare,
    # so a turn there would sweep the body's corners into the wall (tight)
    belief = FreeSpaceBelief()
    belief.observe_ray((0, 0), 90, 0.55, 0.5)
    belief.observe_ray((0, 0), 0, 2.3, 0.5)  # and along +y: 4 cells, 0.3 m to spare
    assert belief.tight == {(1, 0)}
    # to (1, 1): two ways of two steps; the one that does not turn in the tight cell
    assert belief.plan((0, 0), [(1, 1)]) == [(0, 0), (0, 1), (1, 1)]
    # the tight cell as the goal: straight in, no turn there is needed
    assert belief.plan((0, 0), [(1, 0)]) == [(0, 0), (1, 0)]
    # room to spare: not tight
    roomy = FreeSpaceBelief()
    roomy.observe_ray((0, 0), 90, 0.7, 0.5)
    assert not roomy.tight


def test_a_way_that_turns_in_a_tight_cell_is_told() -> None:
    belief = FreeSpaceBelief()
    belief.observe_ray((0, 0), 90, 0.55, 0.5)  # (1, 0) leaves the nose at a wall
    state = MapState(current=0, heading=0.0, candidates=(), places=(), edges=(),
                     has_coordinates=True, has_topology=True, free_space=belief)
    assert state.turns_tight([(0, 0), (1, 0), (1, 1)])  # turns in it
    assert not state.turns_tight([(0, 0), (0, 1), (1, 1)])  # round it
    assert not state.turns_tight([(0, 0), (1, 0)])  # ends in it: no turn there
    assert not state.turns_tight([(1, 0), (1, 1), (1, 2)])  # begins in it: already there
