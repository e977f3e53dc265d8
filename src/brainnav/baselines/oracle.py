"""The ``oracle`` baseline: a privileged decision centre that knows the map and the goals.

Each step it reads the robot's true pose and plans, by breadth-first search over the lattice
of places the robot can reach in whole steps (the same four one-step candidates the rule
centre chooses among), the fewest moves into the current goal's success region; a lattice
move is possible where the simulator's occupancy grid (with any obstacle that has appeared)
is free along it and perception has not reported it blocked. When the lattice offers no way
it falls back to the walkable candidate geodesically nearest to the region. It moves on to
the next goal once inside the current one's region and stops inside the last. A person goal
is followed for a few steps before stopping. It is the ceiling
for SPL among agents that move one step at a time on the candidate lattice.

It reads nothing of the instruction: its plan is the task's goals (one subgoal in words per
goal). Its lattice is laid on the simulator's true geometry (that is what makes it an oracle),
not a second belief about free space: the agent's own map is never consulted beyond the
candidates perception reports blocked.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from typing import Any, ClassVar

import numpy as np

from brainnav.decision.base import DecisionContext
from brainnav.errors import UsageError
from brainnav.goals import Goal
from brainnav.interfaces import Capability
from brainnav.mapping import Candidate
from brainnav.robots.base import Robot
from brainnav.sim.geometry import (
    OccupancyGrid,
    distance_field,
    line_of_sight,
    occupancy_grid,
    rectangle_distance,
)
from brainnav.sim.layout import Layout
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    Direction,
    MacroAction,
    Pose,
    Subgoal,
    heading_difference,
    heading_of,
)

Node = tuple[int, int]
_NEIGHBOURS: tuple[Node, ...] = ((0, 1), (1, 0), (0, -1), (-1, 0))
MAX_NODES = 20000  # a search bound: far more than any scene's lattice
#: Aim this far inside a success region: the robot moves in whole steps and must end inside.
MARGIN = 0.15
FOLLOW_STEPS = 4  # steps spent close to a person before stopping (see docs/metrics.md)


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
        self._index = 0
        self._motion = 0
        self._followed = 0
        self._grid_key: tuple[str, ...] = ()
        self._grid: OccupancyGrid = occupancy_grid(layout)
        self._fields: dict[Any, np.ndarray] = {}
        self._origin: Pose | None = None  # the lattice's origin: where the episode began
        self._edges: dict[tuple[Node, Node], bool] = {}  # lattice moves known free or not

    # --------------------------------------------------------------------- interface
    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        if not instruction.strip():  # it plans on the goals, and still refuses no instruction
            raise UsageError("the instruction is empty; say where to go")
        self._index = self._motion = self._followed = 0
        self._origin, self._edges = None, {}
        return tuple(Subgoal.in_words(goal.label) for goal in self.goals)

    def decide(self, context: DecisionContext) -> Decision:
        self.calls += 1
        pose = self.robot.ground_truth()
        assert pose is not None  # composition only builds it over a simulator
        dynamic = self.robot.ground_truth_objects()
        if self._origin is None:
            self._origin = pose
        self._refresh_grid()
        while self._index < len(self.goals) - 1 and self._inside(self.goals[self._index],
                                                                 pose, dynamic):
            self._index += 1
        goal = self.goals[self._index]
        if goal.kind == "motions":
            return self._motions(goal)
        if self._inside(goal, pose, dynamic):
            if goal.kind != "person" or self._followed >= FOLLOW_STEPS:
                return self._decision("Inside the last goal's region: stop.",
                                      Action(ActionKind.STOP), (MacroAction.STOP,))
            self._followed += 1
        return self._step_towards(goal, pose, dynamic, context.map.candidates)

    # ---------------------------------------------------------------------- helpers
    def _decision(self, thought: str, action: Action,
                  commands: tuple[MacroAction, ...]) -> Decision:
        plan = tuple(("[now] " if i == self._index else "") + g.label
                     for i, g in enumerate(self.goals))
        return Decision(thought, plan, action, commands, subgoal_index=self._index)

    def _inside(self, goal: Goal, pose: Pose, dynamic: dict[str, Any]) -> bool:
        return goal.distance(pose.x, pose.y, dynamic) <= goal.radius - MARGIN / 3

    def _motions(self, goal: Goal) -> Decision:
        if self._motion >= len(goal.actions) or goal.actions[self._motion] == "stop":
            return self._decision("The commanded motions are done: stop.",
                                  Action(ActionKind.STOP), (MacroAction.STOP,))
        action = MacroAction.parse(goal.actions[self._motion])
        self._motion += 1
        return self._decision(f"Commanded motion: {action.value}.",
                              Action(ActionKind.MACRO), (action,))

    def _refresh_grid(self) -> None:
        """Re-rasterise when an obstacle appears (persons move, so they are left out)."""
        world = getattr(self.robot, "world", None)
        extra = [o for o in (world.objects() if world is not None else ())
                 if o.dynamic and o.category != "person"]
        key = tuple(sorted(o.id for o in extra))
        if key != self._grid_key:
            solid = tuple(dataclasses.replace(o, dynamic=False) for o in extra)
            layout = dataclasses.replace(self.layout, objects=self.layout.objects + solid)
            self._grid, self._grid_key, self._fields = occupancy_grid(layout), key, {}
            self._edges = {k: v for k, v in self._edges.items() if not v}  # keep what was seen

    # ------------------------------------------------------------------ the lattice
    def _node(self, pose: Pose) -> Node:
        assert self._origin is not None
        local = pose.relative_to(self._origin)
        return round(local.x / self.step_length), round(local.y / self.step_length)

    def _world(self, node: Node) -> Pose:
        assert self._origin is not None
        return Pose(node[0] * self.step_length, node[1] * self.step_length).in_world(
            self._origin)

    def _free(self, a: Node, b: Node) -> bool:
        if (a, b) not in self._edges:
            pa, pb = self._world(a), self._world(b)
            self._edges[(a, b)] = (self._grid.is_free(pb.x, pb.y) and line_of_sight(
                self._grid, np.array([pa.x, pa.y]), np.array([pb.x, pb.y])))
        return self._edges[(a, b)]

    def _note_blocked(self, here: Node, pose: Pose, candidates: tuple[Candidate, ...]) -> None:
        for candidate in candidates:
            if not candidate.walkable:
                self._edges[(here, self._neighbour(here, pose, int(candidate.direction)))] = False

    def _neighbour(self, here: Node, pose: Pose, direction: int) -> Node:
        assert self._origin is not None
        turn = heading_difference(pose.heading + 90.0 * direction, self._origin.heading)
        dx, dy = _NEIGHBOURS[round(turn / 90.0) % 4]
        return here[0] + dx, here[1] + dy

    def _lattice_step(self, goal: Goal, pose: Pose, dynamic: dict[str, Any]) -> Node | None:
        """The first move of a fewest-moves lattice path into the goal's region, if any."""
        start = self._node(pose)
        parent: dict[Node, Node | None] = {start: None}
        queue = deque([start])
        while queue and len(parent) < MAX_NODES:
            node = queue.popleft()
            place = self._world(node)
            if node != start and goal.distance(place.x, place.y, dynamic) <= goal.radius - 0.05:
                # walk back to the node whose parent is the start (only the start has None)
                while (back := parent[node]) is not None and back != start:
                    node = back
                return node
            for dx, dy in _NEIGHBOURS:
                nxt = (node[0] + dx, node[1] + dy)
                if nxt not in parent and self._free(node, nxt):
                    parent[nxt] = node
                    queue.append(nxt)
        return None

    def _field(self, goal: Goal, dynamic: dict[str, Any]) -> np.ndarray:
        target = goal
        if goal.kind == "person" and goal.object_id in dynamic:
            x, y = dynamic[goal.object_id][:2]
            target = dataclasses.replace(goal, x=float(x), y=float(y))
        key = (target.label, target.x, target.y)
        if key not in self._fields:
            self._fields[key] = distance_field(self._grid, _region(self._grid, target))
        return self._fields[key]

    def _cost(self, field: np.ndarray, x: float, y: float) -> float:
        grid = self._grid
        row, col = grid.world_to_cell(x, y)
        if not grid.inside(row, col) or grid.blocked[row, col]:
            cell = grid.nearest_free_cell(x, y)
            if cell is None:
                return math.inf
            row, col = cell
            # standing in an inflated cell is allowed, but costs the way out of it
            return float(field[row, col]) + math.dist((x, y), grid.cell_to_world(row, col))
        return float(field[row, col])

    def _step_towards(self, goal: Goal, pose: Pose, dynamic: dict[str, Any],
                      candidates: tuple[Candidate, ...]) -> Decision:
        here = self._node(pose)
        self._note_blocked(here, pose, candidates)
        step = self._lattice_step(goal, pose, dynamic)
        if step is not None:
            target = self._world(step)
            turn = heading_difference(heading_of(target.x - pose.x, target.y - pose.y),
                                      pose.heading)
            direction = Direction.towards(turn)
            best = next((c for c in candidates if c.direction is direction and c.walkable),
                        None)
            if best is not None:
                return self._decision(f"Towards {goal.label} along the lattice.",
                                      Action(ActionKind.MOVE, best.place), best.commands)
        return self._nearest_candidate(goal, pose, dynamic, candidates)

    def _nearest_candidate(self, goal: Goal, pose: Pose, dynamic: dict[str, Any],
                           candidates: tuple[Candidate, ...]) -> Decision:
        field = self._field(goal, dynamic)
        scored = []
        for candidate in candidates:
            if not candidate.walkable:
                continue
            target = pose.moved(self.step_length, 90.0 * int(candidate.direction))
            scored.append((self._cost(field, target.x, target.y), int(candidate.direction),
                           candidate))
        if not scored:
            return self._decision("No way is walkable: turn around.",
                                  Action(ActionKind.MACRO), (MacroAction.TURN_AROUND,))
        cost, _, best = min(scored, key=lambda s: (s[0], s[1]))
        return self._decision(f"Towards {goal.label}: {cost:.2f} m of shortest path left.",
                              Action(ActionKind.MOVE, best.place), best.commands)


def _region(grid: OccupancyGrid, goal: Goal) -> np.ndarray:
    """Centres of the free cells inside a goal's success region, shrunk by MARGIN."""
    free = np.argwhere(~grid.blocked)
    centres = grid.cell_centres(free)
    radius = max(goal.radius - MARGIN, 0.05)
    if goal.footprints:
        near = np.min([rectangle_distance(centres, np.array(f)) for f in goal.footprints],
                      axis=0) <= radius
    else:
        extra = 0.25 if goal.kind == "person" else 0.0  # the person's body
        near = np.linalg.norm(centres - np.array([goal.x, goal.y]), axis=1) <= radius + extra
    points = centres[near]
    if len(points) == 0:  # a region the grid cannot reach: head for the goal itself
        points = np.array([[goal.x, goal.y]])
    return np.asarray(points, dtype=float)
