from __future__ import annotations

import pytest

from brainnav.decision.base import DecisionContext
from brainnav.decision.rule import RuleDecisionCenter
from brainnav.errors import UsageError
from brainnav.interfaces import Robot
from brainnav.mapping import DualMap
from brainnav.memory import Memory
from brainnav.motion import MotionUnit
from brainnav.types import (
    ActionKind,
    Direction,
    MacroAction,
    MotionResult,
    Observation,
    PerceivedObject,
    Perception,
    Pose,
    ViewPerception,
)


def perception(pose: Pose, walkable=(True, True, True, True), objects=None,
               free: float = 3.0) -> Perception:
    objects = objects or {}
    return Perception(tuple(
        ViewPerception(Direction(i), pose.heading + 90 * i, tuple(objects.get(i, ())),
                       walkable[i], free if walkable[i] else 0.2) for i in range(4)))


class Episode:
    """Drives a decision center with a real dual map and memory over synthetic views."""

    def __init__(self, instruction: str, step_length: float = 0.5) -> None:
        self.center = RuleDecisionCenter()
        self.subgoals = self.center.plan(instruction)
        self.instruction = instruction
        self.step_length = step_length
        self.map = DualMap(step_length)
        self.memory = Memory()
        self.step = 0

    def decide(self, pose: Pose, seen: Perception, collided: bool = False):
        state = self.map.update(pose, seen)
        self.memory.observe(self.step, state.current, pose, seen)
        context = DecisionContext(self.step, self.instruction, pose, seen, state,
                                  self.memory.recall(state.current), 25 - self.step,
                                  self.step_length, last_collided=collided)
        self.step += 1
        return self.center.decide(context), state


def test_heads_for_a_target_in_sight_and_stops_when_close() -> None:
    episode = Episode("Find a blue trash can.")
    bin_ahead = {0: [PerceivedObject("trash_can", "blue", None, 2.0, 0.0)]}
    decision, state = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=bin_ahead))
    assert decision.action.kind is ActionKind.MOVE
    assert decision.action.place == state.candidates[0].place
    assert decision.commands == (MacroAction.FORWARD,)
    assert "blue trash can" in decision.thought and decision.plan[0].startswith("[now]")
    close = {0: [PerceivedObject("trash_can", "blue", None, 0.6, 0.0)]}
    decision, _ = episode.decide(Pose(0, 1.5, 0), perception(Pose(0, 1.5, 0), objects=close))
    assert decision.action.kind is ActionKind.STOP and decision.commands == (MacroAction.STOP,)


def test_turns_towards_a_target_seen_to_the_side() -> None:
    episode = Episode("Walk to the cabinet.")
    left = {3: [PerceivedObject("cabinet", "grey", None, 2.0, 0.0)]}
    decision, state = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=left))
    assert decision.commands == (MacroAction.TURN_LEFT, MacroAction.FORWARD)
    assert decision.action.place == state.candidates[3].place


def test_explores_unvisited_places_while_the_target_is_unseen() -> None:
    episode = Episode("Find a blue trash can.")
    decision, state = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0)))
    assert decision.action.kind is ActionKind.MOVE and "explore" in decision.thought
    assert decision.action.place == state.candidates[0].place  # straight on first


def test_backtracks_from_a_dead_end_along_the_map() -> None:
    episode = Episode("Find a blue trash can.")
    start = Pose(0, 0, 0)
    # at the start only forward and left are open; left stays unexplored
    _, first = episode.decide(start, perception(start, walkable=(True, False, False, True)))
    episode.map.record_move(first.current, first.candidates[0].place, True)
    # one step on, a dead end: only the way back is open
    here = Pose(0, 0.5, 0)
    decision, state = episode.decide(here, perception(here, walkable=(False, False, True,
                                                                       False)))
    assert decision.action.kind is ActionKind.BACKTRACK
    target = first.candidates[3].place  # the unvisited place left of the start
    assert decision.action.place == target
    assert decision.action.path == (state.current, first.current, target)
    assert "dead end" in decision.thought


def test_literal_motions_one_per_step_then_stop() -> None:
    episode = Episode("Follow these steps: move forward, turn left, and stop.")
    pose = Pose(0, 0, 0)
    kinds = []
    for _ in range(3):
        decision, _ = episode.decide(pose, perception(pose))
        kinds.append((decision.action.kind, decision.commands))
    assert kinds == [(ActionKind.MACRO, (MacroAction.FORWARD,)),
                     (ActionKind.MACRO, (MacroAction.TURN_LEFT,)),
                     (ActionKind.STOP, (MacroAction.STOP,))]


def test_between_two_objects_goes_to_the_middle() -> None:
    episode = Episode("Move in between the box and the chair.")
    seen = {0: [PerceivedObject("box", "cardboard", None, 2.0, -27.0),
                PerceivedObject("chair", "red", None, 2.0, 27.0)]}
    pose = Pose(0, 0, 0)
    decision, _ = episode.decide(pose, perception(pose, objects=seen))
    assert decision.action.kind is ActionKind.MOVE and "middle" in decision.thought
    assert decision.commands == (MacroAction.FORWARD,)


class PointRobot(Robot):
    """A point on an open floor that goes where it is told."""

    name = "point"

    def __init__(self, pose: Pose) -> None:
        self.pose = pose
        self.commands: list[MacroAction] = []

    def capture(self) -> Observation:
        return Observation(views=(), pose=self.pose)

    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        self.commands.append(action)
        self.pose = self.pose.moved(0, action.turn).moved(self.step_length * action.translation)
        return MotionResult(action, self.pose, distance_moved=self.step_length)

    def stop(self) -> None:
        pass


def test_backtracking_follows_the_maps_shortest_path_to_its_frontier() -> None:
    """What the agent does at a dead end: the center asks the map for its nearest unvisited
    place and the fewest-steps path there; the motion unit walks it with absolute headings."""
    episode = Episode("Find a blue trash can.")
    # walk a 3 x 3 ring of places clockwise, every way open, to the place next to the start,
    # where only the way to the start is open
    poses = [Pose(0, 0, 0), Pose(0, 0.5, 0), Pose(0, 1.0, 90), Pose(0.5, 1.0, 90),
             Pose(1.0, 1.0, 180), Pose(1.0, 0.5, 180), Pose(1.0, 0.0, 270), Pose(0.5, 0.0, 270)]
    previous = None
    for pose in poses:
        dead_end = pose is poses[-1]
        walkable = (True, False, False, False) if dead_end else (True, True, True, True)
        decision, state = episode.decide(pose, perception(pose, walkable=walkable))
        if previous is not None:
            episode.map.record_move(previous, state.current, True)
        previous = state.current
    assert decision.action.kind is ActionKind.BACKTRACK and "dead end" in decision.thought
    target = decision.action.place
    assert target == state.frontier()[0]
    assert target not in {p.id for p in state.places if p.visited}
    assert decision.action.path == state.shortest_path(state.current, target)
    assert len(decision.action.path) == 3  # through the start: two steps, not round the ring
    robot = PointRobot(poses[-1])
    report = MotionUnit(robot).execute(decision, state)
    assert [leg for leg in report.legs] == [(a, b, True) for a, b in zip(
        decision.action.path, decision.action.path[1:], strict=False)]
    assert state.cell_of(robot.pose.x, robot.pose.y) == state.cell_of(*state.position(target))
    assert robot.commands[0] is MacroAction.FORWARD  # already facing the start


@pytest.mark.parametrize(("step_length", "forwards"), [(0.25, 8), (0.5, 4)])
def test_metres_become_steps_of_the_robot_at_decide_time(step_length: float,
                                                         forwards: int) -> None:
    episode = Episode("Move forward 2 metres, then stop.", step_length)
    commands = []
    pose = Pose(0, 0, 0)
    for _ in range(forwards + 1):
        decision, _ = episode.decide(pose, perception(pose))
        commands.extend(decision.commands)
        pose = pose.moved(step_length * sum(c.translation for c in decision.commands))
    assert commands == [MacroAction.FORWARD] * forwards + [MacroAction.STOP]


def test_plan_refuses_a_noun_it_cannot_ground() -> None:
    with pytest.raises(UsageError, match="'flux capacitor'") as info:
        RuleDecisionCenter().plan("Go to the flux capacitor near the window")
    assert info.value.exit_code == 2



def test_a_target_seen_back_the_way_it_came_is_one_backtrack_over_the_visited_places(
        ) -> None:
    """Heading for what is in sight over places already visited is the paper's
    backtracking: one decision to the last visited place on the route, not a move each."""
    episode = Episode("Find a blue trash can.")
    previous = None
    for k in range(4):  # up a corridor, open ahead and behind only
        pose = Pose(0, 0.5 * k, 0)
        decision, state = episode.decide(pose, perception(pose, walkable=(True, False, True,
                                                                           False)))
        if previous is not None:
            episode.map.record_move(previous, state.current, True)
        previous = state.current
    start = state.places[0].id
    here = Pose(0, 2.0, 0)
    behind = {2: [PerceivedObject("trash_can", "blue", None, 3.0, 0.0)]}  # at y = -1
    decision, state = episode.decide(here, perception(here, walkable=(True, False, True, False),
                                                      objects=behind))
    episode.map.record_move(previous, state.current, True)
    assert decision.action.kind is ActionKind.BACKTRACK and "blue trash can" in decision.thought
    path = decision.action.path
    assert path[0] == state.current and decision.action.place == path[-1] == start
    visited = {p.id for p in state.places if p.visited}
    assert set(path) <= visited and len(path) == 5
    assert decision.commands == ()  # the motion unit walks it, with absolute headings


def test_at_the_last_step_it_stops_within_the_success_radius_rather_than_move_closer(
        ) -> None:
    near = {0: [PerceivedObject("trash_can", "blue", None, 0.9, 0.0)]}
    early = Episode("Find a blue trash can.")
    decision, _ = early.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=near))
    assert decision.action.kind is ActionKind.MOVE  # steps to spare: closer, then stop
    last = Episode("Find a blue trash can.")
    last.step = 24  # of 25: a move now would leave no step to stop in
    decision, _ = last.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=near))
    assert decision.action.kind is ActionKind.STOP
    farther = {0: [PerceivedObject("trash_can", "blue", None, 1.3, 0.0)]}
    last = Episode("Find a blue trash can.")
    last.step = 24  # outside the radius a stop fails anyway: it goes on
    decision, _ = last.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=farther))
    assert decision.action.kind is ActionKind.MOVE


def test_on_the_budgets_last_step_the_robot_stops_beside_the_person_it_follows() -> None:
    episode = Episode("Find a person and follow them.")
    person = {0: [PerceivedObject("person", None, None, 0.8, 0.0)]}
    decision, _ = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=person))
    assert decision.action.kind is not ActionKind.STOP  # not followed long enough yet
    episode.step = 24  # one step of the 25 left: a move would leave none to stop in
    decision, _ = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=person))
    assert decision.action.kind is ActionKind.STOP


def test_holding_still_by_a_person_a_turn_to_face_them_that_collided_is_not_tried_again(
        ) -> None:
    episode = Episode("Find a person and follow them.")
    beside = {1: [PerceivedObject("person", None, None, 0.5, 0.0)]}  # close, on the right
    decision, _ = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=beside))
    assert decision.commands == (MacroAction.TURN_RIGHT,)  # turns to face them
    decision, _ = episode.decide(Pose(0, 0, 0), perception(Pose(0, 0, 0), objects=beside),
                                 collided=True)
    assert decision.commands == (MacroAction.STOP,)  # the turn hit something: holds still
    assert "hold still" in decision.thought
