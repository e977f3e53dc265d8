from __future__ import annotations

from brainnav.decision.base import DecisionContext
from brainnav.decision.rule import RuleDecisionCenter
from brainnav.mapping import DualMap
from brainnav.memory import Memory
from brainnav.types import (
    ActionKind,
    Direction,
    MacroAction,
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
    """Drives a decision centre with a real dual map and memory over synthetic views."""

    def __init__(self, instruction: str) -> None:
        self.center = RuleDecisionCenter()
        self.subgoals = self.center.plan(instruction)
        self.instruction = instruction
        self.map = DualMap(0.5)
        self.memory = Memory()
        self.step = 0

    def decide(self, pose: Pose, seen: Perception):
        state = self.map.update(pose, seen)
        self.memory.observe(self.step, state.current, pose, seen)
        context = DecisionContext(self.step, self.instruction, self.subgoals, pose, seen, state,
                                  self.memory.recall(state.current), 25 - self.step, 0.5)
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
