"""The offline ``rule`` decision centre: a deterministic planner with a model's output shape.

Each step it grounds the current subgoal in what memory holds (objects seen, with positions
on the coordinate map), plans a path over its free-space belief (A*) and moves one place along
it; while the target has not been seen it explores the nearest unvisited place, walking back
along the topological map (backtracking) when the way ahead is a dead end. Without the
coordinate map it falls back to steering by the bearing of what it sees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from brainnav.decision.base import DecisionContext
from brainnav.decision.grid_planner import FreeSpaceBelief
from brainnav.decision.instruction import parse_instruction
from brainnav.interfaces import Capability
from brainnav.mapping import Candidate, MapState
from brainnav.mapping.coordinates import Cell, quarter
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

_QUARTER_STEPS: dict[int, Cell] = {0: (0, 1), 90: (1, 0), 180: (0, -1), 270: (-1, 0)}
_TURNS = {Direction.FRONT: (), Direction.RIGHT: (MacroAction.TURN_RIGHT,),
          Direction.BACK: (MacroAction.TURN_AROUND,), Direction.LEFT: (MacroAction.TURN_LEFT,)}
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
        self._belief = FreeSpaceBelief()
        self._learned: dict[tuple[int, int], str] = {}  # map edges already in the belief

    # ----------------------------------------------------------------------- step 0
    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        self._subgoals = parse_instruction(instruction)
        self._index = self._motion_cursor = self._followed = 0
        self._belief = FreeSpaceBelief()
        self._learned = {}
        return self._subgoals

    # -------------------------------------------------------------------- each step
    def decide(self, context: DecisionContext) -> Decision:
        self.calls += 1
        if not self._subgoals:
            self.plan(context.instruction)
        self._learn(context)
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
    def _cell(self, position: tuple[float, float], step: float) -> Cell:
        return (round(position[0] / step), round(position[1] / step))

    def _learn(self, context: DecisionContext) -> None:
        """Fold the map's connections and the views' free distances into the belief."""
        state, step = context.map, context.step_length
        if not state.has_coordinates:
            return
        positions: dict[int, tuple[float, float] | None] | None = None
        for a, b, kind in state.edges:
            if self._learned.get((a, b)) == kind:
                continue  # only what changed since the last step
            self._learned[(a, b)] = kind
            if positions is None:
                positions = {p.id: p.position for p in state.places}
            pa, pb = positions.get(a), positions.get(b)
            if pa is None or pb is None:
                continue
            self._belief.set_edge(self._cell(pa, step), self._cell(pb, step), kind != "blocked",
                                  force=kind == "motion")
        here = self._cell((context.pose.x, context.pose.y), step)
        for view in context.perception.views:
            self._belief.observe_ray(here, _QUARTER_STEPS[quarter(view.heading)],
                                     view.free_distance, step)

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
            near = [o for o in objects if matches_category(o.category, target.near)
                    and o.position is not None]
            with_near = [o for o in found if o.position is not None and any(
                math.dist(o.position, n.position) <= self.settings.near_radius  # type: ignore[arg-type]
                for n in near)]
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
        if self._motion_cursor >= len(subgoal.motions):
            return None
        command = subgoal.motions[self._motion_cursor]
        self._motion_cursor += 1
        if command is MacroAction.STOP:
            self._index = len(self._subgoals)  # a spoken "stop" ends the instruction
            return self._decision(f"The instruction says to stop now (command "
                                  f"{self._motion_cursor} of {len(subgoal.motions)}).",
                                  Action(ActionKind.STOP), (MacroAction.STOP,), context)
        return self._decision(
            f"Command {self._motion_cursor} of {len(subgoal.motions)}: "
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
        turn = heading_difference(person.heading, context.pose.heading)
        if abs(turn) <= 45:
            return None
        if abs(turn) >= 135:
            return MacroAction.TURN_AROUND
        return MacroAction.TURN_RIGHT if turn > 0 else MacroAction.TURN_LEFT

    # --------------------------------------------------------------------- movement
    def _approach(self, position: tuple[float, float] | None, target: RememberedObject | None,
                  context: DecisionContext, thought: str, subgoal: Subgoal,
                  exact: bool = False) -> Decision:
        if position is None or not context.map.has_coordinates:
            heading = target.heading if target else context.pose.heading
            return self._steer(context, heading, thought, subgoal)
        step = context.step_length
        here = self._cell((context.pose.x, context.pose.y), step)
        goals = self._goal_cells(position, step, exact)
        path = self._belief.plan(here, goals)
        if path is None or len(path) < 2:
            return self._explore(subgoal, context, thought + " I know no way there yet; "
                                 "I explore instead.")
        return self._move_towards(path[1], context, thought + f" Planned {len(path) - 1} "
                                  "steps.")

    def _goal_cells(self, position: tuple[float, float], step: float, exact: bool) -> set[Cell]:
        """Cells to stand on: near enough to the object, not on it."""
        cx, cy = position[0] / step, position[1] / step
        reach = (self.settings.between_tolerance if exact else self.settings.reach_distance)
        cells = set()
        span = math.ceil(reach / step) + 1
        for i in range(math.floor(cx) - span, math.ceil(cx) + span + 1):
            for j in range(math.floor(cy) - span, math.ceil(cy) + span + 1):
                gap = math.dist((i * step, j * step), position)
                if (gap <= max(reach, step * 0.75) and (exact or gap >= 0.25)
                        and (i, j) not in self._belief.blocked_cells):
                    cells.add((i, j))
        if not cells:
            cells.add((round(cx), round(cy)))
        return cells

    def _candidate_for(self, cell: Cell, context: DecisionContext) -> Candidate | None:
        step = context.step_length
        for candidate in context.map.candidates:
            if candidate.position is not None and self._cell(candidate.position, step) == cell:
                return candidate
        return None

    def _move_towards(self, cell: Cell, context: DecisionContext, thought: str) -> Decision:
        candidate = self._candidate_for(cell, context)
        if candidate is None:  # cannot happen with a consistent map; never guess a move
            return self._decision(thought + " The next place is not a candidate; I stop.",
                                  Action(ActionKind.STOP), (MacroAction.STOP,), context)
        return self._move(candidate, context, thought)

    def _move(self, candidate: Candidate, context: DecisionContext, thought: str) -> Decision:
        commands = (*_TURNS[candidate.direction], MacroAction.FORWARD)
        return self._decision(f"{thought} I go {candidate.direction.label} to place "
                              f"{candidate.place}.", Action(ActionKind.MOVE, candidate.place),
                              commands, context)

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
        target = self._nearest_unvisited(state, context)
        if target is not None:
            path, place = target
            return self._decision(
                f"{thought} Nothing new is reachable from here (a dead end), so I backtrack "
                f"along the map to unvisited place {place} ({len(path) - 1} steps).",
                Action(ActionKind.BACKTRACK, place, tuple(path)), (), context)
        return self._decision(f"{thought} There is nowhere left to explore; I stop.",
                              Action(ActionKind.STOP), (MacroAction.STOP,), context)

    def _preferred_directions(self, subgoal: Subgoal) -> list[Direction]:
        if "turn_left" in subgoal.hints:
            return [Direction.LEFT, Direction.FRONT, Direction.RIGHT, Direction.BACK]
        if "turn_right" in subgoal.hints:
            return [Direction.RIGHT, Direction.FRONT, Direction.LEFT, Direction.BACK]
        return [Direction.FRONT, Direction.LEFT, Direction.RIGHT, Direction.BACK]

    def _nearest_unvisited(self, state: MapState,
                           context: DecisionContext) -> tuple[list[int], int] | None:
        """Shortest walkable path to an unvisited place seen as reachable, if any."""
        neighbours: dict[int, list[int]] = {}
        for a, b, kind in state.edges:
            if kind != "blocked":
                neighbours.setdefault(a, []).append(b)
                neighbours.setdefault(b, []).append(a)
        visited = {p.id for p in state.places if p.visited}
        parents: dict[int, int | None] = {state.current: None}
        queue = [state.current]
        for place in queue:  # breadth first: the fewest steps
            if place not in visited:
                path = [place]
                while (parent := parents[path[-1]]) is not None:
                    path.append(parent)
                return path[::-1], place
            for nxt in sorted(neighbours.get(place, [])):
                if nxt not in parents:
                    parents[nxt] = place
                    queue.append(nxt)
        return None
