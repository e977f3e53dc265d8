"""Task goals in the scene frame, and whether an episode reached them.

A goal is an object (success: stop within ``radius`` of its footprint, in sight of it: see
:meth:`Goal.distance`), a point, a walking
person (within ``radius`` of where the person is when the robot stops), or a motion sequence
(the literal commands carried out, ending within ``radius`` of the expected end point).
Everything here works on logged values, so metrics can be recomputed from episode logs.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from brainnav.geometry import rectangle_distance, segments_hit_rectangles
from brainnav.types import Pose, Subgoal, SubgoalKind

PERSON_RADIUS = 0.25  # metres from a person's centre to the edge of their body
#: Within this many metres of an object, what counts is the nearest part of it in sight (the
#: straight line to it crossing no wall); a point this close that sees no part of it counts
#: as this far (behind a wall is not at the object). R2R's 3 m, so both conventions see it.
SIGHT_RANGE = 3.0
#: Points along each footprint edge tested for sight, and how far short of the footprint the
#: line of sight stops (so a window set in its wall, or a door in its opening, is seen).
_SIGHT_SAMPLES = 24
_SIGHT_SHORT = 0.06
Corners = tuple[tuple[float, float], ...]
GoalKind = Literal["object", "point", "person", "motions"]


@dataclass(frozen=True, slots=True)
class Goal:
    kind: GoalKind
    label: str
    x: float  # for an object, the footprint centre; for a person, where they start
    y: float
    radius: float = 1.0
    object_id: str | None = None
    footprints: tuple[Corners, ...] = ()  # any of these objects
    actions: tuple[str, ...] = ()  # for motion goals
    #: wall pieces (corners) within SIGHT_RANGE of a footprint: what can hide the object
    walls: tuple[Corners, ...] = ()
    #: 0: reached in the task's order; n > 0: one of the n-th set of consecutive goals the
    #: instruction lets come in any order ("visit the sofa and the door, in any order")
    group: int = 0

    def distance(self, x: float, y: float,
                 dynamic: dict[str, Sequence[float]] | None = None) -> float:
        """Metres from a point to the goal (the footprint's nearest point for an object)."""
        if self.kind == "person" and dynamic and self.object_id in dynamic:
            px, py = dynamic[self.object_id][:2]
            # to the person's body, not their centre, as for any other object
            return max(0.0, math.hypot(x - px, y - py) - PERSON_RADIUS)
        if self.footprints:
            point = np.array([[x, y]])
            straight = min(float(rectangle_distance(point, np.array(f))[0])
                           for f in self.footprints)
            if not self.walls or straight > SIGHT_RANGE:
                return straight
            return self._in_sight(x, y)
        return math.hypot(x - self.x, y - self.y)

    def _in_sight(self, x: float, y: float) -> float:
        """Metres to the nearest footprint point the line of sight reaches (SIGHT_RANGE when
        walls hide every part within it)."""
        here = np.array([x, y])
        samples = np.vstack([_boundary(np.array(f, dtype=float)) for f in self.footprints])
        gaps = np.linalg.norm(samples - here, axis=1)
        near = gaps <= SIGHT_RANGE
        samples, gaps = samples[near], gaps[near]
        if len(samples) == 0:
            return SIGHT_RANGE
        towards = (here - samples) / np.maximum(gaps, 1e-9)[:, None]
        ends = samples + towards * np.minimum(_SIGHT_SHORT, gaps)[:, None]
        hidden = segments_hit_rectangles(np.broadcast_to(here, ends.shape), ends,
                                         np.array(self.walls, dtype=float))
        seen = gaps[~hidden]
        return float(seen.min()) if len(seen) else SIGHT_RANGE

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "label": self.label, "x": self.x, "y": self.y,
                "radius": self.radius, "object_id": self.object_id,
                "footprints": [[list(p) for p in f] for f in self.footprints],
                "actions": list(self.actions),
                "walls": [[list(p) for p in w] for w in self.walls],
                **({"group": self.group} if self.group else {})}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Goal:
        return cls(kind=data["kind"], label=data["label"], x=data["x"], y=data["y"],
                   radius=data.get("radius", 1.0), object_id=data.get("object_id"),
                   footprints=tuple(tuple(tuple(p) for p in f)
                                    for f in data.get("footprints", ())),
                   actions=tuple(data.get("actions", ())),
                   walls=tuple(tuple(tuple(p) for p in w) for w in data.get("walls", ())),
                   group=int(data.get("group", 0)))


def start_goal(start: Pose, radius: float = 1.0) -> Goal:
    """The place the episode began, as a goal: where "come back to where you started" ends."""
    return Goal("point", "the start", float(start.x), float(start.y), radius)


def return_goals(subgoals: Sequence[Subgoal], start: Pose | None) -> tuple[Goal, ...]:
    """The goal an instruction that ends by going back to the start is judged at, when no
    task says its goals: the start, which the ground truth knows without a task."""
    if start is None or not subgoals:
        return ()
    last = subgoals[-1]
    if last.kind is SubgoalKind.RETURN and not last.targets:
        return (start_goal(start),)
    return ()


#: The most orders of a task's goals tried (a group of 6 has 720).
MAX_ORDERS = 720


def goal_orders(goals: Sequence[Goal]) -> list[tuple[int, ...]]:
    """Every order the goals may be reached in, as indices into ``goals``: the task's order,
    with each run of consecutive goals of one group (:attr:`Goal.group`) in every order
    (the order as given first; at most MAX_ORDERS)."""
    runs: list[list[int]] = []
    for i, goal in enumerate(goals):
        if runs and goal.group and goals[runs[-1][0]].group == goal.group:
            runs[-1].append(i)
        else:
            runs.append([i])
    orders: list[tuple[int, ...]] = []
    for pick in itertools.product(*(itertools.permutations(run) for run in runs)):
        orders.append(tuple(i for part in pick for i in part))
        if len(orders) >= MAX_ORDERS:
            break
    return orders


def _boundary(corners: np.ndarray) -> np.ndarray:
    """Points along a footprint's four edges, corners included."""
    t = np.linspace(0.0, 1.0, _SIGHT_SAMPLES, endpoint=False)[:, None]
    return np.vstack([corners[i] + (corners[(i + 1) % 4] - corners[i]) * t for i in range(4)])


@dataclass(frozen=True, slots=True)
class Outcome:
    success: bool
    navigation_error: float
    reached: tuple[bool, ...] = field(default=())  # each goal, in the task's order


#: (goal, x, y, moving things' positions) -> metres; (goal, metres) -> arrived
Measure = Callable[[Goal, float, float, dict[str, Sequence[float]]], float]
Within = Callable[[Goal, float], bool]


def judge(goals: Sequence[Goal], positions: Sequence[tuple[float, float]], stopped: bool,
          actions: Sequence[str] = (),
          dynamic: Sequence[dict[str, Sequence[float]]] | None = None, *,
          measure: Measure | None = None, within: Within | None = None) -> Outcome:
    """Success: every goal reached in order (within its radius at some point of the path, each
    after the previous one), the robot chose to stop, and it stopped within the last goal's
    radius. ``dynamic`` gives the positions of moving goals at each path point. Goals of an
    any-order group may be reached in any of their orders: the best order's outcome counts
    (a success first, then the most goals reached, then the nearest end).

    ``measure`` and ``within`` replace :meth:`Goal.distance` and ``d <= goal.radius`` (the
    other conventions of brainnav.episode.verdict.SuccessRule: 3 m, strict, to the centre)."""
    if not goals or not positions:
        return Outcome(False, math.inf)
    if not any(g.group for g in goals):
        return _judge_in_order(goals, positions, stopped, actions, dynamic, measure, within)
    best: Outcome | None = None
    for order in goal_orders(goals):
        said = _judge_in_order([goals[i] for i in order], positions, stopped, actions,
                               dynamic, measure, within)
        reached = [False] * len(goals)
        for i, hit in zip(order, said.reached, strict=True):
            reached[i] = hit
        outcome = Outcome(said.success, said.navigation_error, tuple(reached))
        if best is None or (outcome.success, sum(outcome.reached), -outcome.navigation_error) \
                > (best.success, sum(best.reached), -best.navigation_error):
            best = outcome
    assert best is not None
    return best


def _judge_in_order(goals: Sequence[Goal], positions: Sequence[tuple[float, float]],
                    stopped: bool, actions: Sequence[str],
                    dynamic: Sequence[dict[str, Sequence[float]]] | None,
                    measure: Measure | None, within: Within | None) -> Outcome:
    moving = dynamic or [{}] * len(positions)
    distance: Measure = measure or (lambda g, x, y, d: g.distance(x, y, d))
    arrived: Within = within or (lambda g, d: d <= g.radius)
    reached: list[bool] = []
    cursor = 0
    for goal in goals:
        hit = next((i for i in range(cursor, len(positions))
                    if arrived(goal, distance(goal, *positions[i], moving[i]))), None)
        reached.append(hit is not None)
        cursor = hit if hit is not None else len(positions)
    last = goals[-1]
    error = distance(last, *positions[-1], moving[-1])
    success = all(reached) and stopped and arrived(last, error)
    if last.kind == "motions":
        success = success and tuple(actions) == last.actions
    return Outcome(success, error, tuple(reached))
