"""The decision centre interface and what it is given each step."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from brainnav.mapping import MapState
from brainnav.memory import Recall
from brainnav.types import Decision, Observation, Perception, Pose, Subgoal


@dataclass(frozen=True, slots=True)
class DecisionContext:
    """Everything the Prefrontal Decision Center sees at one step."""

    step: int
    instruction: str
    subgoals: tuple[Subgoal, ...]
    pose: Pose  # odometry, the start is (0, 0) facing 0
    perception: Perception
    map: MapState
    recall: Recall
    steps_left: int
    step_length: float
    last_collided: bool = False
    #: the raw views, for decision centres that look at images themselves (MapGPT)
    observation: Observation | None = None


class DecisionCenter(Protocol):
    name: str
    #: How many times the centre reasoned (model calls for a model-backed centre).
    calls: int

    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        """Step 0: split the instruction into ordered subgoals (raises UsageError if it can't)."""
        ...

    def decide(self, context: DecisionContext) -> Decision:
        """Steps 4, 6, 7: reason about the situation and choose the next action."""
        ...
