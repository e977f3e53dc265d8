"""The ``oracle`` baseline: a privileged decision center that knows the map and the goals.

At its first decision it reads the robot's true pose and plans, once, the fewest moves
through every goal of the task on the agent's own action lattice
(:class:`brainnav.tasks.lattice.Lattice`: the four one-step candidates the rule center chooses
among, anchored at the start pose and heading) over the simulator's true geometry, with the
obstacles the task's events will drop already known, and with "any X" goals chained jointly.
Then it follows the plan move by move. It replans only when something it could not foresee
is in the way: a walking person across the next planned move, or a move that did not end
where the plan said (a collision). A plan is a fixed sequence, so the oracle never oscillates.

A person goal moves, so that leg is planned afresh each step towards where the person is
(the person and any other walker being obstacles), and once close the oracle follows for
:data:`~brainnav.tasks.lattice.FOLLOW_STEPS` steps before stopping. A motions goal's plan is
the commanded motions. The oracle reads nothing of the instruction: its plan is the task's
goals; its lattice is laid on the simulator's truth, never on the agent's map or perception.
It is the ceiling for SPL among agents that move one step at a time on the candidate lattice.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from brainnav.decision.base import DecisionContext
from brainnav.errors import UsageError
from brainnav.interfaces import Capability
from brainnav.mapping import Candidate
from brainnav.robots.base import Robot
from brainnav.scene.layout import Layout, PlacedObject
from brainnav.tasks.contact import move_sweep, overlaps
from brainnav.tasks.goals import PERSON_RADIUS, Goal
from brainnav.tasks.lattice import (
    FOLLOW_STEPS,
    TURNS,
    Events,
    Lattice,
    LatticePlan,
    in_region,
    plan_best_order,
)
from brainnav.tasks.lattice import Decision as Commands
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    MacroAction,
    Pose,
    Subgoal,
)

_DIRECTION_OF = {MacroAction.TURN_RIGHT: 1, MacroAction.TURN_AROUND: 2,
                 MacroAction.TURN_LEFT: 3}
#: How far (metres) the true pose may be from the plan's before the oracle replans.
OFF_PLAN = 0.05
#: How far inside a person's region (metres) the oracle aims to meet them.
INTERCEPT_MARGIN = 0.3


class OracleDecisionCenter:
    name = "oracle"
    # a privileged baseline: it plans on the true pose and map
    requires: ClassVar[frozenset[Capability]] = frozenset({Capability.SIM_TRUTH})

    def __init__(self, robot: Robot, layout: Layout, goals: tuple[Goal, ...],
                 step_length: float = 0.5) -> None:
        if not goals:
            raise UsageError("the oracle needs a task with goals (use --task or a suite)")
        self.robot, self.layout, self.goals = robot, layout, goals
        self.step_length = step_length
        self.calls = 0
        self.replans = 0  # plans made after the first (a person in the way, a collision)
        self._reset()

    def _reset(self) -> None:
        self._lattice: Lattice | None = None
        self._plan: LatticePlan | None = None
        self._leg = 0  # the plan's leg being carried out
        self._within = 0  # the decision within that leg (a motions leg has several)
        self._reached = 0
        self._followed = 0
        #: the commanded motions carried out literally (no lattice plan fits them from here)
        self._literal: int | None = None

    # --------------------------------------------------------------------- interface
    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        if not instruction.strip():  # it plans on the goals, and still refuses no instruction
            raise UsageError("the instruction is empty; say where to go")
        self._reset()
        return tuple(Subgoal.in_words(goal.label) for goal in self.goals)

    def decide(self, context: DecisionContext) -> Decision:
        self.calls += 1
        pose = self.robot.ground_truth()
        assert pose is not None  # composition only builds it over a simulator
        dynamic = self.robot.ground_truth_objects()
        if self._lattice is None:  # the lattice's origin: where the episode began
            self._lattice = Lattice(self.layout, pose, self.step_length)
        self._advance(pose, dynamic)
        candidates = context.map.candidates
        if self._reached >= len(self.goals):
            return self._stop("Every goal reached: stop.")
        goal = self.goals[self._reached]
        if goal.kind == "person":
            return self._chase(goal, pose, dynamic, candidates)
        if goal.kind == "motions" and self._literal is not None:
            return self._commanded(goal)
        if self._plan is None:
            if self._reached == 0 and any(g.group for g in self.goals):
                # an any-order group: the order with the fewest decisions, kept from now on
                self._plan, self.goals = plan_best_order(self._lattice, self.goals,
                                                         self._state(pose))
            else:
                self._plan = self._lattice.plan(self.goals, self._state(pose))
            self._leg = self._within = 0
        elif not self._on_plan(pose) or self._blocked_ahead():
            self._replan(pose)
        if self._plan is None or self._leg >= len(self._plan.legs):
            return self._fallback(goal, pose, candidates)
        return self._follow(goal, candidates)

    # ---------------------------------------------------------------------- helpers
    def _decision(self, thought: str, action: Action,
                  commands: tuple[MacroAction, ...]) -> Decision:
        index = min(self._reached, len(self.goals) - 1)
        plan = tuple(("[now] " if i == index else "") + g.label
                     for i, g in enumerate(self.goals))
        return Decision(thought, plan, action, commands, subgoal_index=index)

    def _stop(self, thought: str) -> Decision:
        return self._decision(thought, Action(ActionKind.STOP), (MacroAction.STOP,))

    def _advance(self, pose: Pose, dynamic: dict[str, Any]) -> None:
        """Count the goals reached, in order, as the verdict does (several at one place)."""
        while self._reached < len(self.goals):
            goal = self.goals[self._reached]
            if goal.kind == "motions":
                if self._plan is None or self._leg < len(self._plan.legs) or \
                        not in_region(goal, pose.x, pose.y):
                    return
            elif goal.kind == "person" or not in_region(goal, pose.x, pose.y, dynamic):
                return
            self._reached += 1

    def _state(self, pose: Pose) -> tuple[int, int, int, int, Events]:
        assert self._lattice is not None
        x, y, q = self._lattice.node(pose)
        return x, y, q, self._reached, self._events()

    def _events(self) -> Events:
        """The task's events as the world has fired them so far (the plan's state)."""
        assert self._lattice is not None
        world = getattr(self.robot, "world", None)
        if world is None:
            return self._lattice.initial_events()
        landed = []
        for item in world.appearing:
            at = item.placed
            landed.append(None if at is None else (round(at.x, 6), round(at.y, 6),
                                                   round(at.heading, 6)))
        if len(landed) != len(self._lattice.events):
            return self._lattice.initial_events()
        return tuple(landed), int(world.steps)

    def _on_plan(self, pose: Pose) -> bool:
        assert self._plan is not None
        if self._within:  # inside a motions leg: the plan's poses are per leg
            return True
        expected = self._plan.poses[min(self._leg, len(self._plan.poses) - 1)]
        turned = abs((pose.heading - expected.heading + 180.0) % 360.0 - 180.0)
        return math.dist((pose.x, pose.y), (expected.x, expected.y)) <= OFF_PLAN and turned < 10

    def _persons(self) -> list[PlacedObject]:
        world = getattr(self.robot, "world", None)
        return [o for o in (world.objects() if world is not None else ())
                if o.category == "person"]

    def _blocked_ahead(self) -> bool:
        """Whether a walking person stands across the next planned move."""
        assert self._plan is not None
        if self._leg >= len(self._plan.legs) or self._within:
            return False
        persons = self._persons()
        if not persons:
            return False
        start = self._plan.poses[self._leg]
        end = self._plan.poses[self._leg + 1]
        heading = end.heading
        sweep = move_sweep(Pose(start.x, start.y, heading), self.step_length)
        return overlaps(sweep, np.array([p.footprint() for p in persons]))

    def _replan(self, pose: Pose) -> None:
        """Plan again from here, with the walking persons where they are now as obstacles."""
        assert self._lattice is not None
        self.replans += 1
        persons = self._persons()
        lattice = self._lattice
        if persons:
            lattice = Lattice(self.layout, lattice.start, self.step_length, extra=persons)
        plan = lattice.plan(self.goals, self._state(pose))
        if plan is None and persons:  # walled in by a person: the plan without them
            plan = self._lattice.plan(self.goals, self._state(pose))
        self._plan, self._leg, self._within = plan, 0, 0

    def _follow(self, goal: Goal, candidates: tuple[Candidate, ...]) -> Decision:
        assert self._plan is not None
        leg = self._plan.legs[self._leg]
        commands = leg[self._within]
        self._within += 1
        if self._within >= len(leg):
            self._leg, self._within = self._leg + 1, 0
        if goal.kind == "motions":
            return self._decision(f"Commanded motion: {commands[0].value}.",
                                  Action(ActionKind.MACRO), commands)
        return self._move(commands, goal, candidates, "along the planned lattice path")

    def _move(self, commands: Commands, goal: Goal, candidates: tuple[Candidate, ...],
              why: str) -> Decision:
        direction = _DIRECTION_OF.get(commands[0], 0)
        candidate = next(c for c in candidates if int(c.direction) == direction)
        return self._decision(f"Towards {goal.label} {why}.",
                              Action(ActionKind.MOVE, candidate.place), candidate.commands)

    def _fallback(self, goal: Goal, pose: Pose, candidates: tuple[Candidate, ...]) -> Decision:
        """No lattice plan from here: commanded motions are carried out as commanded (a
        jittered start may put a wall where the lattice would need room, and the instruction
        still asks for them); inside the last goal, stop; else turn and look again."""
        if goal.kind == "motions":
            self._literal = 0
            return self._commanded(goal)
        if self._reached >= len(self.goals) - 1 and in_region(goal, pose.x, pose.y):
            return self._stop("Inside the last goal's region: stop.")
        self._plan = None  # plan again next step (a person may have moved on)
        return self._decision("No way on the lattice from here: turn round.",
                              Action(ActionKind.MACRO), (MacroAction.TURN_AROUND,))

    def _commanded(self, goal: Goal) -> Decision:
        """The next of the goal's commanded motions, literally; stop after the last."""
        assert self._literal is not None
        if self._literal >= len(goal.actions) or goal.actions[self._literal] == "stop":
            return self._stop("The commanded motions are done: stop.")
        action = MacroAction.parse(goal.actions[self._literal])
        self._literal += 1
        return self._decision(f"Commanded motion: {action.value}.", Action(ActionKind.MACRO),
                              (action,))

    # ----------------------------------------------------------------------- persons
    def _chase(self, goal: Goal, pose: Pose, dynamic: dict[str, Any],
               candidates: tuple[Candidate, ...]) -> Decision:
        """Plan afresh towards where the person is now; once close, follow, then stop."""
        assert self._lattice is not None
        where = dynamic.get(goal.object_id or "")
        target = goal if where is None else dataclasses.replace(goal, x=float(where[0]),
                                                                 y=float(where[1]))
        persons = self._persons()
        lattice = Lattice(self.layout, self._lattice.start, self.step_length, extra=persons) \
            if persons else self._lattice
        x, y, q = lattice.node(pose)
        if in_region(target, pose.x, pose.y):
            if self._followed >= FOLLOW_STEPS:
                return self._stop(f"Close to {goal.label} after following: stop.")
            self._followed += 1
            move = self._intercept(goal, lattice, (x, y, q, 0, self._events()))
            if move is not None:  # keep with them: where they will be after this move
                return self._move(move, goal, candidates, "keeping with them")
            return self._keep_close(target, lattice, (x, y, q), candidates)
        move = self._intercept(goal, lattice, (x, y, q, 0, self._events()))
        if move is None:
            plan = lattice.plan((target,), (x, y, q, 0, self._events()))
            move = plan.legs[0][0] if plan is not None and plan.legs else None
        if move is None:
            return self._decision(f"No way to {goal.label} now: turn round.",
                                  Action(ActionKind.MACRO), (MacroAction.TURN_AROUND,))
        return self._move(move, goal, candidates, "where they will be")

    def _intercept(self, goal: Goal, lattice: Lattice, state: tuple[int, int, int, int, Events]
                   ) -> Commands | None:
        """Towards where the walking person will be when the robot gets there: the oracle
        knows their route and speed (it does not know they wait for a robot in the way)."""
        world = getattr(self.robot, "world", None)
        walker = next((w for w in getattr(world, "walkers", ()) if w.spec.id == goal.object_id),
                      None)
        if world is None or walker is None:
            return None
        config = world.config
        travelled = walker.travelled
        waiting = max(0.0, walker.spec.start_time - world.time)

        def where(t: float) -> tuple[float, float]:
            pose = walker.pose_at(travelled + walker.spec.speed * max(0.0, t - waiting))
            return pose.x, pose.y

        def duration(commands: Commands) -> float:
            return sum(abs(c.turn) / config.angular_speed
                       + abs(c.translation) * self.step_length / config.linear_speed
                       for c in commands)

        # aim well inside the region: the prediction ignores the person's waiting
        reach = goal.radius + PERSON_RADIUS - INTERCEPT_MARGIN
        return lattice.intercept(state, where, reach, duration, max_decisions=40)

    def _keep_close(self, target: Goal, lattice: Lattice, node: tuple[int, int, int],
                    candidates: tuple[Candidate, ...]) -> Decision:
        """A free move that stays in the person's region, nearest them; else a turn."""
        x, y, q = node
        options = []
        for direction, turn in enumerate(TURNS):
            heading = (q + direction) % 4
            if not (lattice.turn_free(x, y, q, turn)
                    and lattice.move_free(x, y, heading, self.step_length)):
                continue
            dx, dy = ((0, 1), (1, 0), (0, -1), (-1, 0))[heading]
            end = lattice.pose(x + dx, y + dy, heading)
            if in_region(target, end.x, end.y):
                options.append((math.hypot(end.x - target.x, end.y - target.y), direction))
        if options:
            _, direction = min(options)
            candidate = next(c for c in candidates if int(c.direction) == direction)
            return self._decision(f"Following {target.label}.",
                                  Action(ActionKind.MOVE, candidate.place), candidate.commands)
        return self._decision(f"Following {target.label}: facing them.",
                              Action(ActionKind.MACRO), (MacroAction.TURN_RIGHT,))
