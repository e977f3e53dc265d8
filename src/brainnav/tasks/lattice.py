"""Exact fewest-move paths on the agent's own action lattice, over the simulator's true geometry.

The agent moves one decision at a time to one of four candidates: front, right, back or left,
each a quarter turn (none for front; right and left turn 90 degrees, back turns around) and
then one ``step_length`` forward (:class:`brainnav.mapping.Candidate`). From a start pose the
places it can reach form a lattice of ``step_length`` cells in the start frame, and its heading
is always the start heading plus a multiple of 90 degrees. A lattice move is *free* when the
robot could make it in the simulator without touching anything: the turn in place (the body's
rectangle at every 3-degree sub-step, as the simulator checks contacts) and the translation
(the rectangle swept from one cell to the next) clear every wall piece and solid object the
body can touch. That test is stricter than the ground-truth perceiver's "walkable" (three
rays free for a step, :mod:`brainnav.perception.ground_truth`), so every free move is one the
agent would also see walkable, and no move the robot could make is missing but for the
:data:`CLEARANCE` kept from surfaces.

:class:`Lattice` finds, by breadth-first search over (cell, heading, goals reached, events
fired), the fewest moves through every goal of a task in order: the best chain over all the
footprints of an "any X" goal jointly (a joint search, not leg by leg), into each goal's
success region (not its centre). Obstacles a task's events drop are known from the start:
the search carries, per event, where it will land given the robot's pose when it fires (an
obstacle "1 m ahead at step 2" lands where the path puts it). Persons walk, so they are no
obstacles here; the oracle replans round one only when it blocks a planned move.

Used by the oracle (:mod:`brainnav.baselines.oracle`), the reference path
(:mod:`brainnav.tasks.reference_paths`, SPL's lattice length) and the task generator
(:func:`oracle_can_finish`).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from brainnav.scene.landing import ObstacleLanding
from brainnav.scene.layout import Layout, PlacedObject
from brainnav.scene.schema import DynamicObstacle
from brainnav.tasks.contact import (
    TURN_REACH,
    Obstacles,
    close_to,
    move_clear,
    move_sweep,
    overlaps,
    turn_clear,
    turn_sweep,
)
from brainnav.tasks.goals import PERSON_RADIUS, Goal, goal_orders
from brainnav.types import MacroAction, Pose

#: A search bound: far more states than any scene's lattice holds.
MAX_STATES = 400_000
FOLLOW_STEPS = 4  # steps the oracle follows a person before stopping (docs/metrics.md)
_EPS = 1e-6  # a lattice point on a region's boundary is inside (the verdict is inclusive)
#: The turn each candidate direction makes before its step (front, right, back, left).
TURNS = (0.0, 90.0, 180.0, -90.0)

Cell = tuple[int, int]
#: (cell x, cell y, quarter heading, goals reached, events fired) with events a tuple of
#: (where each event's obstacle landed, or None) and the macro actions carried out so far.
Events = tuple[tuple[tuple[float, float, float] | None, ...], int]
State = tuple[int, int, int, int, Events]


# --------------------------------------------------------------------------- events
def _event_body(spec: DynamicObstacle, at: tuple[float, float, float] = (0.0, 0.0, 0.0)
                ) -> PlacedObject:
    """An event's obstacle as a placed object at (x, y, heading), as the simulator makes it."""
    from brainnav.scene.layout import place_object
    from brainnav.scene.schema import SceneObject

    return place_object(SceneObject(id=spec.id, category=spec.category, colour=spec.colour,
                                    size=spec.size, x=at[0], y=at[1], heading=at[2]), 0,
                        dynamic=True)


def _event_obstacle(spec: DynamicObstacle, at: tuple[float, float, float]) -> np.ndarray:
    """The footprint (4, 2) of an event's obstacle landed at (x, y, heading)."""
    return _event_body(spec, at).footprint()


def _due(spec: DynamicObstacle, macros: int, pose: Pose) -> bool:
    trigger = spec.trigger
    if trigger.step is not None:
        return macros >= trigger.step
    assert trigger.near is not None
    return math.hypot(pose.x - trigger.near[0], pose.y - trigger.near[1]) <= trigger.radius


# --------------------------------------------------------------------------- the plan
Decision = tuple[MacroAction, ...]  # the macro actions of one decision


@dataclass(frozen=True)
class LatticePlan:
    """A fewest-moves plan. ``legs[i]`` takes the robot from ``poses[i]`` to ``poses[i + 1]``:
    one candidate move (a decision of a turn and a step), or a motions goal's literal commands
    (one decision each)."""

    legs: tuple[tuple[Decision, ...], ...]
    poses: tuple[Pose, ...]  # the start, then the pose after each leg
    goal_after: tuple[int, ...]  # goals reached at each pose
    moves: int  # translations made: the lattice length is moves * step_length
    step_length: float

    @property
    def length(self) -> float:
        return self.moves * self.step_length

    @property
    def decisions(self) -> int:
        return sum(len(leg) for leg in self.legs)

    @property
    def points(self) -> np.ndarray:
        return np.array([(p.x, p.y) for p in self.poses], dtype=float).reshape(-1, 2)


class Lattice:
    """The action lattice anchored at ``start`` over a layout's true geometry."""

    def __init__(self, layout: Layout, start: Pose, step_length: float = 0.5,
                 extra: Sequence[PlacedObject] = (),
                 events: Sequence[DynamicObstacle] | None = None) -> None:
        self.layout, self.start, self.step_length = layout, start, step_length
        self.obstacles = Obstacles.of(layout, extra)
        self.events = tuple(layout.spec.dynamic_obstacles if events is None else events)
        self._landing = ObstacleLanding(layout)
        self._landings: dict[tuple[int, tuple[float, float, float]], tuple[float, float,
                                                                            float]] = {}
        xmin, ymin, xmax, ymax = layout.bounds
        self._bounds = (xmin - 1.0, ymin - 1.0, xmax + 1.0, ymax + 1.0)
        self._moves: dict[tuple[int, int, int], bool] = {}
        self._turns: dict[tuple[int, int, int, int], bool] = {}
        self._landed: dict[tuple[float, float, float], np.ndarray] = {}
        self._poses: dict[tuple[int, int, int], Pose] = {}
        self._regions: dict[tuple[int, int, int], bool] = {}  # (goal id, cell) inside?

    # ---------------------------------------------------------------------- poses
    def pose(self, x: int, y: int, quarter: int) -> Pose:
        key = (x, y, quarter)
        if key not in self._poses:
            local = Pose(x * self.step_length, y * self.step_length, 90.0 * quarter)
            self._poses[key] = local.in_world(self.start)
        return self._poses[key]

    def node(self, pose: Pose) -> tuple[int, int, int]:
        """The lattice cell and quarter heading nearest a world pose."""
        local = pose.relative_to(self.start)
        return (round(local.x / self.step_length), round(local.y / self.step_length),
                round(local.heading / 90.0) % 4)

    # ------------------------------------------------------------------ free moves
    def _inside(self, pose: Pose) -> bool:
        x0, y0, x1, y1 = self._bounds
        return x0 <= pose.x <= x1 and y0 <= pose.y <= y1

    def turn_free(self, x: int, y: int, quarter: int, turn: float,
                  landed: Sequence[np.ndarray] = ()) -> bool:
        """Whether the body can turn in place by ``turn`` degrees at a cell."""
        if turn == 0:
            return True
        # turning right from one heading sweeps what turning left from the next one does
        key = (x, y, quarter, int(turn)) if turn > 0 else (x, y, (quarter - 1) % 4, 90)
        if turn == 180.0:
            key = (x, y, quarter % 2, 180)  # and a half turn from the opposite heading
        pose = self.pose(x, y, quarter)
        if key not in self._turns:
            self._turns[key] = turn_clear(pose, turn, self.obstacles)
        if not self._turns[key]:
            return False
        close = close_to(landed, pose, TURN_REACH)
        return not close or not overlaps(turn_sweep(pose, turn), np.array(close))

    def move_free(self, x: int, y: int, quarter: int, distance: float,
                  landed: Sequence[np.ndarray] = ()) -> bool:
        """Whether the body can translate ``distance`` (one step, or minus one) from a cell."""
        key = (x, y, quarter if distance > 0 else quarter + 4)
        pose = self.pose(x, y, quarter)
        if key not in self._moves:
            self._moves[key] = self._inside(pose.moved(distance)) and move_clear(
                pose, distance, self.obstacles)
        if not self._moves[key]:
            return False
        close = close_to(landed, pose, TURN_REACH + abs(distance))
        return not close or not overlaps(move_sweep(pose, distance), np.array(close))

    def _landed_shapes(self, events: Events) -> list[np.ndarray]:
        shapes = []
        for spec, at in zip(self.events, events[0], strict=True):
            if at is not None:
                if at not in self._landed:
                    self._landed[at] = _event_obstacle(spec, at)
                shapes.append(self._landed[at])
        return shapes

    def _fire(self, events: Events, pose: Pose) -> Events:
        """The events after one more macro action, ending at ``pose``."""
        landed, macros = events
        macros += 1
        if all(at is not None for at in landed):
            return landed, 0  # everything fired: the count no longer matters
        fired = tuple(at if at is not None or not _due(spec, macros, pose)
                      else self.landing(index, pose)
                      for index, (spec, at) in enumerate(zip(self.events, landed,
                                                             strict=True)))
        return fired, macros

    def landing(self, index: int, pose: Pose) -> tuple[float, float, float]:
        """Where event ``index``'s obstacle lands when it fires with the robot at ``pose``:
        where the simulator puts it (:class:`brainnav.scene.movers.Appearing`)."""
        spec = self.events[index]
        if spec.ahead is None:
            assert spec.x is not None and spec.y is not None
            return (spec.x, spec.y, spec.heading)
        key = (index, (round(pose.x, 6), round(pose.y, 6), round(pose.heading, 6)))
        if key not in self._landings:
            landed = self._landing.pose(_event_body(spec), spec.ahead, pose)
            self._landings[key] = (round(landed.x, 6), round(landed.y, 6),
                                   round(landed.heading, 6))
        return self._landings[key]

    def initial_events(self) -> Events:
        """Events at the start: those due at step 0 fired (the simulator's reset checks)."""
        fired = tuple(self.landing(index, self.start) if _due(spec, 0, self.start) else None
                      for index, spec in enumerate(self.events))
        return fired, 0

    # ----------------------------------------------------------------------- search
    def _advance(self, goals: Sequence[Goal], reached: int, x: int, y: int) -> int:
        """Goals reached once the robot stands at cell (x, y) with ``reached`` reached before
        (several in a row may be reached at one place, as the verdict counts them)."""
        while reached < len(goals) and goals[reached].kind != "motions":
            key = (reached, x, y)
            if key not in self._regions:
                pose = self.pose(x, y, 0)
                self._regions[key] = in_region(goals[reached], pose.x, pose.y)
            if not self._regions[key]:
                break
            reached += 1
        return reached

    def _successors(self, state: State, goals: Sequence[Goal]
                    ) -> list[tuple[tuple[Decision, ...], State, int]]:
        """(commands, next state, translations) of every free decision from a state."""
        x, y, quarter, reached, events = state
        landed = self._landed_shapes(events)
        if reached < len(goals) and goals[reached].kind == "motions":
            nxt = self._motions(state, goals[reached], landed)
            return [] if nxt is None else [nxt]
        out: list[tuple[tuple[Decision, ...], State, int]] = []
        for direction in range(4):
            turn = TURNS[direction]
            if not self.turn_free(x, y, quarter, turn, landed):
                continue
            q = (quarter + direction) % 4
            after = events
            commands: tuple[MacroAction, ...] = ()
            if turn:
                after = self._fire(after, self.pose(x, y, q))
                turned = self._landed_shapes(after)
                commands = (_TURN_ACTIONS[direction],)
            else:
                turned = landed
            if not self.move_free(x, y, q, self.step_length, turned):
                continue
            dx, dy = _QUARTER_STEPS[q]
            end = self.pose(x + dx, y + dy, q)
            after = self._fire(after, end)
            out.append((((*commands, MacroAction.FORWARD),),
                        (x + dx, y + dy, q, self._advance(goals, reached, x + dx, y + dy),
                         after), 1))
        return out

    def _motions(self, state: State, goal: Goal, landed: list[np.ndarray]
                 ) -> tuple[tuple[Decision, ...], State, int] | None:
        """The literal commands of a motions goal, if the body can carry them all out."""
        x, y, quarter, reached, events = state
        commands, moves = [], 0
        for name in goal.actions:
            action = MacroAction.parse(name)
            if action is MacroAction.STOP:
                break
            if action.turn:
                if not self.turn_free(x, y, quarter, action.turn, landed):
                    return None
                quarter = (quarter + round(action.turn / 90.0)) % 4
            if action.translation:
                distance = action.translation * self.step_length
                if not self.move_free(x, y, quarter, distance, landed):
                    return None
                dx, dy = _QUARTER_STEPS[quarter]
                x, y = x + action.translation * dx, y + action.translation * dy
                moves += 1
            events = self._fire(events, self.pose(x, y, quarter))
            landed = self._landed_shapes(events)
            commands.append(action)
        end = self.pose(x, y, quarter)
        done = reached + 1 if in_region(goal, end.x, end.y) else reached
        return tuple((c,) for c in commands), (x, y, quarter, done, events), moves

    def plan(self, goals: Sequence[Goal], start: State | None = None,
             max_decisions: int | None = None) -> LatticePlan | None:
        """The fewest decisions through every goal in order (None if the lattice has no way,
        or none within ``max_decisions``)."""
        self._regions = {}  # per goal index: the goals may differ from the last search
        if start is None:
            x, y, q = self.node(self.start)
            start = (x, y, q, self._advance(goals, 0, x, y), self.initial_events())
        parent: dict[State, tuple[State, tuple[Decision, ...], int] | None] = {start: None}
        depth = {start: 0}
        queue = deque([start])
        while queue and len(parent) < MAX_STATES:
            state = queue.popleft()
            if state[3] >= len(goals):
                return self._unwind(state, parent)
            if max_decisions is not None and depth[state] >= max_decisions:
                continue
            for leg, nxt, moves in self._successors(state, goals):
                if nxt not in parent:
                    parent[nxt] = (state, leg, moves)
                    depth[nxt] = depth[state] + len(leg)
                    queue.append(nxt)
        return None

    def intercept(self, start: State, where: Callable[[float], tuple[float, float]],
                  reach: float, durations: Callable[[Decision], float],
                  max_decisions: int) -> Decision | None:
        """The first decision of the fewest-decision way to within ``reach`` of a moving
        point, ``where(t)`` its position ``t`` seconds from now and ``durations`` how long a
        decision takes (each state is timed along the first way the search found to it)."""
        timed: dict[State, tuple[float, int, Decision | None]] = {start: (0.0, 0, None)}
        queue = deque([start])
        while queue and len(timed) < MAX_STATES:
            state = queue.popleft()
            time, depth, first = timed[state]
            if first is not None:
                here = self.pose(state[0], state[1], state[2])
                px, py = where(time)
                if math.hypot(here.x - px, here.y - py) <= reach:
                    return first
            if depth >= max_decisions:
                continue
            for leg, nxt, _ in self._successors(state, ()):
                if nxt not in timed:
                    timed[nxt] = (time + durations(leg[0]), depth + 1, first or leg[0])
                    queue.append(nxt)
        return None

    def _unwind(self, state: State, parent: dict[State, tuple[State, tuple[Decision, ...],
                                                                int] | None]) -> LatticePlan:
        legs, states, moves = [], [state], 0
        link = parent[state]
        while link is not None:
            before, leg, count = link
            legs.append(leg)
            states.append(before)
            moves += count
            link = parent[before]
        states.reverse()
        legs.reverse()
        return LatticePlan(tuple(legs), tuple(self.pose(s[0], s[1], s[2]) for s in states),
                           tuple(s[3] for s in states), moves, self.step_length)


_QUARTER_STEPS: dict[int, Cell] = {0: (0, 1), 1: (1, 0), 2: (0, -1), 3: (-1, 0)}
_TURN_ACTIONS = {1: MacroAction.TURN_RIGHT, 2: MacroAction.TURN_AROUND, 3: MacroAction.TURN_LEFT}
def plan_best_order(lattice: Lattice, goals: Sequence[Goal], start: State | None = None,
                    max_decisions: int | None = None
                    ) -> tuple[LatticePlan | None, tuple[Goal, ...]]:
    """The fewest-decision plan over every order the goals may be reached in (an any-order
    group's orders; the task's order alone when it has none), and the goals in that order."""
    best: tuple[LatticePlan | None, tuple[Goal, ...]] = (None, tuple(goals))
    for order in goal_orders(goals):
        ordered = tuple(goals[i] for i in order)
        plan = lattice.plan(ordered, start, max_decisions)
        if plan is not None and (best[0] is None or plan.decisions < best[0].decisions):
            best = (plan, ordered)
    return best


def in_region(goal: Goal, x: float, y: float, dynamic: dict[str, Sequence[float]] | None = None
              ) -> bool:
    """Whether a point is inside a goal's success region (a person's where they start, unless
    ``dynamic`` says where they are)."""
    if goal.kind == "person" and not (dynamic and goal.object_id in dynamic):
        return math.hypot(x - goal.x, y - goal.y) - PERSON_RADIUS <= goal.radius + _EPS
    return goal.distance(x, y, dynamic) <= goal.radius + _EPS


def decisions_needed(plan: LatticePlan, goals: Sequence[Goal]) -> int:
    """Decisions the oracle spends on a plan: its moves, the follow steps of a person goal, the
    stop."""
    follow = FOLLOW_STEPS if goals and goals[-1].kind == "person" else 0
    return plan.decisions + follow + 1


def oracle_can_finish(task: object, layout: Layout, step_length: float = 0.5) -> bool:
    """Whether the oracle can finish a task within its step budget on this layout: the scene
    with the task's start and events applied (obstacles it drops, persons it adds), the
    lattice plan through its goals plus the stop (and the follow steps of a person goal) no
    more decisions than ``task.max_steps``."""
    from brainnav.scene.layout import resolve
    from brainnav.tasks.task import Task, resolve_goals, scene_for_task

    assert isinstance(task, Task)
    if task.changes_scene:
        layout = resolve(scene_for_task(task, layout.spec))
    goals = resolve_goals(task, layout)
    start = layout.spec.start
    lattice = Lattice(layout, Pose(start.x, start.y, start.heading), step_length)
    follow = FOLLOW_STEPS if goals and goals[-1].kind == "person" else 0
    plan, goals = plan_best_order(lattice, goals, max_decisions=task.max_steps - 1 - follow)
    return plan is not None and decisions_needed(plan, goals) <= task.max_steps
