from __future__ import annotations

import pytest

from brainnav.mapping import DualMap
from brainnav.mapping.coordinates import candidate_headings, heading_between, quarter
from brainnav.types import Direction, Perception, Pose, ViewPerception


def views(*walkable: bool, free: float = 2.0) -> Perception:
    return Perception(tuple(ViewPerception(Direction(i), 90.0 * i, (), w, free if w else 0.1)
                            for i, w in enumerate(walkable)))


def test_candidate_heading_formula() -> None:
    # theta_i = (theta + 90 i) mod 360
    assert candidate_headings(0) == (0, 90, 180, 270)
    assert candidate_headings(270) == (270, 0, 90, 180)
    assert candidate_headings(93.0) == (93, 183, 273, 3)
    assert quarter(93.0) == 90 and quarter(359) == 0
    assert heading_between((0, 0), (1, 0)) == 90
    assert heading_between((0, 0), (0, -1)) == 180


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
    assert kinds[(0, 1)] == "perception" and kinds[(0, 2)] == "blocked"
    spatial.record_move(0, 1, arrived=True)
    spatial.record_move(0, 3, arrived=False)  # bumped into something perception missed
    state = spatial.update(Pose(0, 0, 0), views(True, False, True, True))
    kinds = {(a, b): kind for a, b, kind in state.edges}
    assert kinds[(0, 1)] == "motion"  # a move made is not downgraded by a later look
    assert kinds[(0, 3)] == "blocked"  # and a collision is not reopened by a look
    assert "Place 0 is connected with Places 1, 4" in state.connectivity_text()
    assert spatial.shortest_path(0, 3) is None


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


def test_coordinate_only_has_no_remembered_connectivity() -> None:
    spatial = DualMap(step_length=0.5, use_topology=False)
    state = spatial.update(Pose(0, 0, 0), views(True, True, True, True))
    assert state.edges == ()
    # the path is planned over the grid of known places
    assert spatial.shortest_path(state.current, state.candidates[0].place) == [0, 1]
