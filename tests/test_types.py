from __future__ import annotations

import math

import pytest

from brainnav.types import (
    Direction,
    MacroAction,
    Pose,
    heading_difference,
    heading_of,
    heading_vector,
    normalize_heading,
)


def test_heading_convention_is_clockwise_from_plus_y() -> None:
    assert heading_vector(0) == pytest.approx((0.0, 1.0))
    assert heading_vector(90) == pytest.approx((1.0, 0.0))
    assert heading_vector(180) == pytest.approx((0.0, -1.0))
    assert heading_vector(270) == pytest.approx((-1.0, 0.0))
    assert heading_of(1, 0) == pytest.approx(90)
    assert heading_of(0, -1) == pytest.approx(180)


def test_normalize_and_difference() -> None:
    assert normalize_heading(-90) == 270
    assert normalize_heading(720) == 0
    assert normalize_heading(-1e-18) == 0.0
    assert heading_difference(10, 350) == pytest.approx(20)
    assert heading_difference(350, 10) == pytest.approx(-20)
    assert heading_difference(180, 0) == 180


def test_pose_moves_along_its_heading() -> None:
    pose = Pose(1.0, 2.0, 90).moved(0.5)
    assert (pose.x, pose.y, pose.heading) == pytest.approx((1.5, 2.0, 90))
    turned = Pose(0, 0, 0).moved(1.0, turn=-90)
    assert (turned.x, turned.y, turned.heading) == pytest.approx((-1.0, 0.0, 270))


def test_frames_round_trip() -> None:
    origin = Pose(3.0, -1.0, 120)
    world = Pose(4.5, 2.0, 33)
    local = world.relative_to(origin)
    back = local.in_world(origin)
    assert (back.x, back.y, back.heading) == pytest.approx((world.x, world.y, world.heading))
    ahead = Pose(0, 1, 0).in_world(origin)  # one metre in front of the origin
    assert ahead.x == pytest.approx(3.0 + math.sin(math.radians(120)))


def test_bearing_is_relative_and_clockwise() -> None:
    pose = Pose(0, 0, 90)
    assert pose.bearing_to(1, 0) == pytest.approx(0)
    assert pose.bearing_to(0, -1) == pytest.approx(90)
    assert pose.bearing_to(0, 1) == pytest.approx(-90)


def test_macro_actions() -> None:
    assert MacroAction.TURN_LEFT.turn == -90 and MacroAction.TURN_RIGHT.turn == 90
    assert MacroAction.BACKWARD.translation == -1
    assert MacroAction.parse("Turn Left") is MacroAction.TURN_LEFT
    with pytest.raises(ValueError, match="unknown macro action"):
        MacroAction.parse("jump")
    assert [d.offset for d in Direction] == [0, 90, 180, 270]


def test_one_direction_to_turns_table() -> None:
    assert [d.turns for d in Direction] == [
        (), (MacroAction.TURN_RIGHT,), (MacroAction.TURN_AROUND,), (MacroAction.TURN_LEFT,)]
    assert [Direction.towards(t) for t in (0, 44, 46, 134, 136, -90, 270, -181, 360)] == [
        Direction.FRONT, Direction.FRONT, Direction.RIGHT, Direction.RIGHT, Direction.BACK,
        Direction.LEFT, Direction.LEFT, Direction.BACK, Direction.FRONT]
    # a view's turns turn the robot by exactly its offset
    assert all(sum(a.turn for a in d.turns) % 360 == d.offset for d in Direction)


def test_subgoals_in_words_and_motions_in_metres() -> None:
    from brainnav.types import MotionCommand, Subgoal, SubgoalKind

    goal = Subgoal.in_words("  Find the fire extinguisher ")
    assert goal.kind is SubgoalKind.TEXT and goal.describe() == "Find the fire extinguisher"
    assert goal.commands(0.5) == ()
    walk = Subgoal(SubgoalKind.MOTIONS, "go 1 m then left",
                   motions=(MotionCommand(MacroAction.FORWARD, 1.0),
                            MotionCommand(MacroAction.TURN_LEFT)))
    assert walk.commands(0.25) == (MacroAction.FORWARD,) * 4 + (MacroAction.TURN_LEFT,)
    assert walk.describe() == "do: forward 1 m, turn left"
