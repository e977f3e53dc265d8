from __future__ import annotations

import math

import pytest

from brainnav.goals import Goal, judge

SQUARE = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))


def test_object_distance_is_to_the_footprint() -> None:
    goal = Goal("object", "box", 0.5, 0.5, footprints=(SQUARE,))
    assert goal.distance(0.5, 0.5) == 0.0
    assert goal.distance(2.0, 0.5) == pytest.approx(1.0)
    assert goal.distance(2.0, 2.0) == pytest.approx(math.sqrt(2))
    assert Goal.from_dict(goal.to_dict()) == goal


def test_success_needs_stop_within_radius_and_goals_in_order() -> None:
    a = Goal("point", "a", 0.0, 2.0)
    b = Goal("point", "b", 2.0, 2.0)
    path = [(0.0, 0.0), (0.0, 1.5), (1.5, 2.0)]
    assert judge([a, b], path, stopped=True).success
    assert not judge([a, b], path, stopped=False).success  # never chose to stop
    assert not judge([b, a], path, stopped=True).success  # a was only reached before b
    exactly = judge([Goal("point", "p", 0.0, 2.5)], path[:2], stopped=True)
    assert exactly.navigation_error == pytest.approx(1.0) and exactly.success
    assert not judge([a], [], stopped=True).success


def test_person_goal_uses_where_the_person_is() -> None:
    goal = Goal("person", "walker", 0.0, 5.0, object_id="walker")
    moving = [{"walker": (0.0, 5.0)}, {"walker": (0.0, 1.5)}]
    outcome = judge([goal], [(0.0, 0.0), (0.0, 0.8)], True, dynamic=moving)
    # 0.7 m between centres, less the body radius
    assert outcome.success and outcome.navigation_error == pytest.approx(0.7 - 0.25)


def test_motion_goal_checks_the_commands() -> None:
    goal = Goal("motions", "moves", 0.0, 0.0, actions=("forward", "backward", "stop"))
    assert judge([goal], [(0, 0), (0, 0.5), (0, 0)], True,
                 actions=["forward", "backward", "stop"]).success
    assert not judge([goal], [(0, 0), (0, 0)], True, actions=["forward", "stop"]).success
