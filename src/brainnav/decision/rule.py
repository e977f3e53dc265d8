"""The offline ``rule`` decision centre: a deterministic planner with a model's output shape.

``plan()`` reads the instruction with the rule parser (:mod:`brainnav.language`). Each step it
grounds the current subgoal in what memory holds (objects seen, with positions on the
coordinate map), asks the map for a route over its free-space belief (A*) and moves one place
along it; while the target has not been seen it explores the nearest unvisited place, walking
back along the topological map (backtracking, the map's fewest-steps path to its frontier)
when the way ahead is a dead end. Without the coordinate map it falls back to steering by the
bearing of what it sees. Literal motions become steps of the robot's step length here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from brainnav.decision.base import DecisionContext
from brainnav.interfaces import Capability
from brainnav.language import parse_instruction
from brainnav.mapping import Candidate, MapState
from brainnav.mapping.coordinates import Cell
from brainnav.memory import RememberedObject
from brainnav.ontology import matches_category
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    Direction,
    MacroAction,
    Subgoal,
    SubgoalKind,
    TargetSpec,
    heading_difference,
    heading_of,
)

#: Bearing windows (degrees from the start heading) of the relation words.
_RELATIONS = {"front": (-50, 50), "left_front": (-95, -5), "right_front": (5, 95),
              "left": (-150, -30), "right": (30, 150), "back": (130, 230)}


@dataclass(frozen=True, slots=True)
class RuleSettings:
    reach_distance: float = 0.75  # an object counts as reached this close (success is 1 m)
    between_tolerance: float = 0.4
    follow_steps: int = 6  # steps spent close behind a person before stopping
    follow_distance: float = 1.2
    near_radius: float = 1.2  # "the table where the flowerpot is": the two within this


class RuleDecisionCenter:
    name = "rule"
    # it reads only the perception
    requires: ClassVar[frozenset[Capability]] = frozenset()

    def __init__(self, settings: RuleSettings | None = None) -> None:
        self.settings = settings or RuleSettings()
        self.calls = 0
        self._subgoals: tuple[Subgoal, ...] = ()
        self._index = 0
        self._motion_cursor = 0
        self._followed = 0

    # ----------------------------------------------------------------------- step 0
    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        """The instruction as the rule parser reads it (UsageError naming what it cannot
        ground); the centre keeps these subgoals for the episode."""
        self._subgoals = parse_instruction(instruction)
        self._index = self._motion_cursor = self._followed = 0
        return self._subgoals

    # -------------------------------------------------------------------- each step
    def decide(self, context: DecisionContext) -> Decision:
        self.calls += 1
        if not self._subgoals:
            self.plan(context.instruction)
        notes: list[str] = []
        while self._index < len(self._subgoals):
            subgoal = self._subgoals[self._index]
            decision = self._pursue(subgoal, context, notes)
            if decision is not None:
                return decision
            notes.append(f"done: {subgoal.describe()}")
            self._index += 1
            self._motion_cursor = self._followed = 0
        return self._decision(" ".join(notes) + " Every subgoal is done, so I stop.",
                              Action(ActionKind.STOP), (MacroAction.STOP,), context)

    def _plan_text(self) -> tuple[str, ...]:
        return tuple(("[done] " if i < self._index else "[now] " if i == self._index else "")
                     + s.describe() for i, s in enumerate(self._subgoals))

    def _decision(self, thought: str, action: Action, commands: tuple[MacroAction, ...],
                  context: DecisionContext) -> Decision:
        return Decision(thought=thought.strip(), plan=self._plan_text(), action=action,
                        commands=commands, subgoal_index=min(self._index,
                                                             len(self._subgoals) - 1))

    # -------------------------------------------------------------------- knowledge
    def _matches(self, obj: RememberedObject, target: TargetSpec) -> bool:
        return (matches_category(obj.category, target.category)
                and (target.colour is None or obj.colour == target.colour)
                and (target.name is None or (obj.name is not None
                                             and target.name.lower() in obj.name.lower())))

    def _ground(self, target: TargetSpec, context: DecisionContext) -> RememberedObject | None:
        """The remembered object the words refer to, nearest first; None if not seen yet."""
        objects = context.recall.objects
        found = [o for o in objects if self._matches(o, target)]
        if target.relation and target.relation in _RELATIONS:
            low, high = _RELATIONS[target.relation]
            found = [o for o in found if o.position is not None and low <= heading_difference(
                heading_of(*o.position), 0.0) <= high] or found
        if target.near:
            near = [o.position for o in objects if matches_category(o.category, target.near)
                    and o.position is not None]
            with_near = [o for o in found if o.position is not None and any(
                math.dist(o.position, n) <= self.settings.near_radius for n in near)]
            # "the table where the flowerpot is": another table will not do; keep looking
            found = with_near
        if not found:
            return None
        here = (context.pose.x, context.pose.y)
        return min(found, key=lambda o: math.dist(here, o.position) if o.position else
                   (o.distance or 99.0))

    # ---------------------------------------------------------------------- pursuit
    def _pursue(self, subgoal: Subgoal, context: DecisionContext,
                notes: list[str]) -> Decision | None:
        """A decision for this subgoal, or None when it is already achieved."""
        if subgoal.kind is SubgoalKind.MOTIONS:
            return self._next_motion(subgoal, context)
        targets = [self._ground(t, context) for t in subgoal.targets]
        prefix = " ".join(notes)
        if any(t is None for t in targets):
            missing = [s.describe() for s, t in zip(subgoal.targets, targets, strict=True)
                       if t is None]
            return self._explore(subgoal, context, f"{prefix} I have not seen the "
                                 f"{' or the '.join(missing)} yet, so I explore.")
        objects = [t for t in targets if t is not None]
        if subgoal.kind is SubgoalKind.BETWEEN:
            return self._go_between(subgoal, objects, context, prefix)
        target = objects[0]
        distance = self._distance_to(target, context)
        if subgoal.kind is SubgoalKind.FOLLOW:
            return self._follow(subgoal, target, distance, context, prefix)
        if distance <= self.settings.reach_distance:
            return None
        return self._approach(target.position, target, context,
                              f"{prefix} I see the {subgoal.targets[0].describe()} about "
                              f"{distance:.1f} m away and head for it.", subgoal)

    def _distance_to(self, target: RememberedObject, context: DecisionContext) -> float:
        # the freshest figure is in the current views, when the object is in one of them
        for view in context.perception.views:
            for obj in view.objects:
                if (obj.category, obj.colour, obj.name) == (target.category, target.colour,
                                                            target.name) and obj.distance:
                    seen_heading = view.heading + obj.bearing
                    if target.position is None or abs(heading_difference(
                            seen_heading, target.heading)) < 25:
                        return obj.distance
        if target.position is None:
            return target.distance or math.inf
        return math.dist((context.pose.x, context.pose.y), target.position)

    def _next_motion(self, subgoal: Subgoal, context: DecisionContext) -> Decision | None:
        # distances said in metres become steps of this robot's step length
        commands = subgoal.commands(context.step_length)
        if self._motion_cursor >= len(commands):
            return None
        command = commands[self._motion_cursor]
        self._motion_cursor += 1
        if command is MacroAction.STOP:
            self._index = len(self._subgoals)  # a spoken "stop" ends the instruction
            return self._decision(f"The instruction says to stop now (command "
                                  f"{self._motion_cursor} of {len(commands)}).",
                                  Action(ActionKind.STOP), (MacroAction.STOP,), context)
        return self._decision(
            f"Command {self._motion_cursor} of {len(commands)}: "
            f"{command.value.replace('_', ' ')}.", Action(ActionKind.MACRO), (command,), context)

    def _go_between(self, subgoal: Subgoal, objects: list[RememberedObject],
                    context: DecisionContext, prefix: str) -> Decision | None:
        a, b = objects
        if a.position is None or b.position is None:
            return self._steer(context, a.heading, f"{prefix} I steer towards the "
                               f"{subgoal.targets[0].describe()}.", subgoal)
        middle = ((a.position[0] + b.position[0]) / 2, (a.position[1] + b.position[1]) / 2)
        gap = math.dist((context.pose.x, context.pose.y), middle)
        if gap <= max(self.settings.between_tolerance, context.step_length * 0.75):
            return None
        return self._approach(middle, None, context, f"{prefix} The middle between the "
                              f"{subgoal.targets[0].describe()} and the "
                              f"{subgoal.targets[1].describe()} is {gap:.1f} m away.", subgoal,
                              exact=True)

    def _follow(self, subgoal: Subgoal, person: RememberedObject, distance: float,
                context: DecisionContext, prefix: str) -> Decision | None:
        """Keep close behind the person for a while, then stop next to them."""
        if distance <= self.settings.follow_distance:
            self._followed += 1
        progress = f"({self._followed}/{self.settings.follow_steps} steps followed)"
        if self._followed >= self.settings.follow_steps and distance <= 1.0:
            return None
        if distance <= self.settings.reach_distance:
            turn = self._face(person, context)
            return self._decision(
                f"{prefix} I am {distance:.1f} m from the person {progress}; I hold still and "
                "let them lead.", Action(ActionKind.MACRO), (turn,) if turn else
                (MacroAction.STOP,), context)
        return self._approach(person.position, person, context,
                              f"{prefix} The person is {distance:.1f} m away {progress}; I "
                              "follow.", subgoal)

    def _face(self, person: RememberedObject, context: DecisionContext) -> MacroAction | None:
        """A turn that brings the person in front, if they are not already."""
        turns = Direction.towards(person.heading - context.pose.heading).turns
        return turns[0] if turns else None

    # --------------------------------------------------------------------- movement
    def _approach(self, position: tuple[float, float] | None, target: RememberedObject | None,
                  context: DecisionContext, thought: str, subgoal: Subgoal,
                  exact: bool = False) -> Decision:
        if position is None or not context.map.has_coordinates:
            heading = target.heading if target else context.pose.heading
            return self._steer(context, heading, thought, subgoal)
        state = context.map
        here = state.cell_of(context.pose.x, context.pose.y)
        path = state.route(here, self._goal_cells(position, state, exact))
        if path is None or len(path) < 2:
            return self._explore(subgoal, context, thought + " I know no way there yet; "
                                 "I explore instead.")
        return self._move_towards(path[1], context, thought + f" Planned {len(path) - 1} "
                                  "steps.")

    def _goal_cells(self, position: tuple[float, float], state: MapState,
                    exact: bool) -> set[Cell]:
        """Cells to stand on: near enough to the object, not on it."""
        step = state.step_length
        cx, cy = position[0] / step, position[1] / step
        reach = (self.settings.between_tolerance if exact else self.settings.reach_distance)
        cells = set()
        span = math.ceil(reach / step) + 1
        for i in range(math.floor(cx) - span, math.ceil(cx) + span + 1):
            for j in range(math.floor(cy) - span, math.ceil(cy) + span + 1):
                gap = math.dist(state.cell_position((i, j)), position)
                if gap <= max(reach, step * 0.75) and (exact or gap >= 0.25):
                    cells.add((i, j))
        if not cells:
            cells.add(state.cell_of(*position))
        return cells

    def _move_towards(self, cell: Cell, context: DecisionContext, thought: str) -> Decision:
        candidate = context.map.candidate_at(cell)
        if candidate is None:  # cannot happen with a consistent map; never guess a move
            return self._decision(thought + " The next place is not a candidate; I stop.",
                                  Action(ActionKind.STOP), (MacroAction.STOP,), context)
        return self._move(candidate, context, thought)

    def _move(self, candidate: Candidate, context: DecisionContext, thought: str) -> Decision:
        return self._decision(f"{thought} I go {candidate.direction.label} to place "
                              f"{candidate.place}.", Action(ActionKind.MOVE, candidate.place),
                              candidate.commands, context)

    def _steer(self, context: DecisionContext, heading: float, thought: str,
               subgoal: Subgoal) -> Decision:
        """Without coordinates: take the walkable view closest to a heading."""
        options = [c for c in context.map.candidates if c.walkable]
        if not options:
            return self._decision(thought + " Every way is blocked; I turn around.",
                                  Action(ActionKind.MACRO), (MacroAction.TURN_AROUND,), context)
        best = min(options, key=lambda c: abs(heading_difference(c.heading, heading)))
        return self._move(best, context, thought)

    def _explore(self, subgoal: Subgoal, context: DecisionContext, thought: str) -> Decision:
        """Go to the nearest unvisited place, preferring the way the instruction hints at."""
        state = context.map
        order = self._preferred_directions(subgoal)
        fresh = [c for c in state.candidates if c.walkable and not c.visited]
        if fresh:
            best = min(fresh, key=lambda c: (order.index(c.direction),
                                             -min(c.free_distance, 5.0)))
            return self._move(best, context, thought)
        frontier = state.frontier()
        if frontier:
            place = frontier[0]
            path = state.shortest_path(state.current, place)
            assert path is not None  # the frontier is what the map can reach
            return self._decision(
                f"{thought} Nothing new is reachable from here (a dead end), so I backtrack "
                f"along the map to unvisited place {place} ({len(path) - 1} steps).",
                Action(ActionKind.BACKTRACK, place, path), (), context)
        return self._decision(f"{thought} There is nowhere left to explore; I stop.",
                              Action(ActionKind.STOP), (MacroAction.STOP,), context)

    def _preferred_directions(self, subgoal: Subgoal) -> list[Direction]:
        if "turn_left" in subgoal.hints:
            return [Direction.LEFT, Direction.FRONT, Direction.RIGHT, Direction.BACK]
        if "turn_right" in subgoal.hints:
            return [Direction.RIGHT, Direction.FRONT, Direction.LEFT, Direction.BACK]
        return [Direction.FRONT, Direction.LEFT, Direction.RIGHT, Direction.BACK]


