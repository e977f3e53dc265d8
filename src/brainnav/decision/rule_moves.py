"""How the rule brain moves: along a planned route, towards a heading, exploring, and the
ways the depth veto stopped (each counts as blocked for the rest of the episode)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from brainnav.decision.base import DecisionContext
from brainnav.decision.rule_frontier import (
    FrontierSearch,
    backtrack_over_visited,
    path_to_follow,
    places_by_cell,
)
from brainnav.decision.rule_match import footprint_distance
from brainnav.decision.rule_semantic import Prior
from brainnav.mapping import Candidate, MapState
from brainnav.mapping.coordinates import Cell
from brainnav.memory import RememberedObject
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    Direction,
    MacroAction,
    Subgoal,
    heading_difference,
    heading_of,
    normalize_heading,
)

MakeDecision = Callable[[str, Action, tuple[MacroAction, ...]], Decision]


def quarter(heading: float) -> int:
    return round(normalize_heading(heading) / 90.0) % 4


class Moves:
    """Movement for the rule center; ``make`` turns a thought and an action into a Decision."""

    def __init__(self, make: MakeDecision, reach_distance: float,
                 between_tolerance: float) -> None:
        self.make = make
        self.reach_distance = reach_distance
        self.between_tolerance = between_tolerance
        self.vetoed: set[tuple[int, int]] = set()  # (place, quarter heading) the veto stopped
        self.last: tuple[int, float] | None = None  # (place, heading) of the last move chosen
        self.search = FrontierSearch()
        self.route: tuple[Cell, ...] = ()  # the last way planned to a target

    def reset(self) -> None:
        self.vetoed.clear()
        self.last = None
        self.search.reset()
        self.route = ()

    # ---------------------------------------------------------------- the depth veto
    def note_veto(self, context: DecisionContext) -> str:
        """Record a vetoed move (the way it took counts as blocked); a note for the thought."""
        if context.depth_veto is None or self.last is None:
            return ""
        place, heading = self.last
        self.vetoed.add((place, quarter(heading)))
        return (f"My last move was refused ({context.depth_veto}), so I take that way as "
                "blocked.")

    def open(self, candidate: Candidate, state: MapState) -> bool:
        """Walkable, not a way the map holds blocked (a move along it failed, so the same
        move is not tried again and again), and not a way the depth veto stopped from here."""
        return state.navigable(candidate) and (state.current, quarter(candidate.heading)) \
            not in self.vetoed

    def open_ways(self, state: MapState) -> list[Candidate]:
        return [c for c in state.candidates if self.open(c, state)]

    # -------------------------------------------------------------------- moving
    def move(self, candidate: Candidate, context: DecisionContext, thought: str) -> Decision:
        self.last = (context.map.current, candidate.heading)
        return self.make(f"{thought} I go {candidate.direction.label} to place "
                         f"{candidate.place}.", Action(ActionKind.MOVE, candidate.place),
                         candidate.commands)

    def stop(self, thought: str) -> Decision:
        return self.make(thought, Action(ActionKind.STOP), (MacroAction.STOP,))

    def steer(self, context: DecisionContext, heading: float, thought: str) -> Decision:
        """Take the open view closest to a heading (without coordinates, or off the route)."""
        options = self.open_ways(context.map)
        if not options:
            return self.make(thought + " Every way is blocked; I turn around.",
                             Action(ActionKind.MACRO), (MacroAction.TURN_AROUND,))
        best = min(options, key=lambda c: abs(heading_difference(c.heading, heading)))
        return self.move(best, context, thought)

    def approach(self, position: tuple[float, float] | None, target: RememberedObject | None,
                 context: DecisionContext, thought: str, subgoal: Subgoal,
                 exact: bool = False) -> Decision:
        if position is None or not context.map.has_coordinates:
            heading = target.heading if target else context.pose.heading
            return self.steer(context, heading, thought)
        state = context.map
        here = state.cell_of(context.pose.x, context.pose.y)
        goals = self.goal_cells(position, state, exact, target)
        path = state.route(here, goals)
        if path is not None and len(path) < 2 and goals - {here}:
            # on a cell near the point remembered, yet not there by the views: another one
            path = state.route(here, goals - {here})
        if path is not None and self.route and self.route[-1] in goals:
            path = list(path_to_follow(self.route, path, state))
        self.route = tuple(path or ())
        if path is None or len(path) < 2:
            far = math.dist((context.pose.x, context.pose.y), position) > 1.0
            heading = heading_of(position[0] - context.pose.x, position[1] - context.pose.y)
            if not far or any(not c.visited for c in self.open_ways(state)) or state.frontier():
                # exploring, but towards it: a frontier on the far side of the map would
                # only lead away from what is already in sight
                return self.explore(subgoal, context, thought + " I know no way there yet; "
                                    "I explore instead, towards it.", heading)
            # nothing left to explore, yet it is in sight: the open way nearest it, not a stop
            return self.steer(context, heading, thought + " I know no way there and nothing "
                              "is left to explore; I take the open way nearest it.")
        candidate = state.candidate_at(path[1])
        if candidate is None:  # cannot happen with a consistent map; never guess a move
            return self.stop(thought + " The next place is not a candidate; I stop.")
        if not self.open(candidate, state):  # the depth veto stopped it: go round it
            heading = heading_of(position[0] - context.pose.x, position[1] - context.pose.y)
            return self.steer(context, heading, thought + " The planned way was refused; I "
                              "take the open way nearest the target.")
        thought += f" Planned {len(path) - 1} steps."
        back = backtrack_over_visited(path, places_by_cell(state))
        if back:  # the paper's backtracking: one decision over places already visited
            self.last = None
            return self.make(f"{thought} I go back over places I have been to place "
                             f"{back[-1]} ({len(back) - 1} steps) on the way.",
                             Action(ActionKind.BACKTRACK, back[-1], back), ())
        return self.move(candidate, context, thought)

    def can_get_closer(self, position: tuple[float, float], context: DecisionContext,
                       exact: bool = False, within: int | None = None,
                       target: RememberedObject | None = None) -> bool:
        """Whether the map knows a route to a cell near enough to the object (of at most
        ``within`` steps, when given)."""
        state = context.map
        if not state.has_coordinates:
            return True
        here = state.cell_of(context.pose.x, context.pose.y)
        path = state.route(here, self.goal_cells(position, state, exact, target))
        return path is not None and len(path) >= 2 and (within is None
                                                          or len(path) - 1 <= within)

    def goal_cells(self, position: tuple[float, float], state: MapState, exact: bool,
                   target: RememberedObject | None = None) -> set[Cell]:
        """Cells to stand on: near enough to the object, not on it. Near enough to the point
        it was seen at, or, where memory knows the floor it covers, to any of that with no
        wall the views saw in between (anywhere along a 1.6 m window, as the success test
        judges)."""
        reach = self.between_tolerance if exact else self.reach_distance
        if exact or target is None:
            cells = self._cells_within(position, 0.0, state, reach,
                                       lambda p: math.dist(p, position), exact)
        else:  # not behind a door's wall, however near the point it was seen at
            cells = self._cells_within(position, 0.0, state, reach, lambda p: math.inf
                                       if target.behind(p) else math.dist(p, position), exact)
        if not exact and target is not None and target.centre and target.footprint:
            extent = math.hypot(target.footprint.width, target.footprint.depth) / 2
            cells |= self._cells_within(
                target.centre, extent, state, reach,
                lambda p: footprint_distance(target, p, state) or math.inf, exact)
        if not cells:
            cells.add(state.cell_of(*position))
        return cells

    @staticmethod
    def _cells_within(middle: tuple[float, float], extent: float, state: MapState,
                      reach: float, gap: Callable[[tuple[float, float]], float],
                      exact: bool) -> set[Cell]:
        step = state.step_length
        cx, cy = middle[0] / step, middle[1] / step
        span = math.ceil((reach + extent) / step) + 1
        cells = set()
        for i in range(math.floor(cx) - span, math.ceil(cx) + span + 1):
            for j in range(math.floor(cy) - span, math.ceil(cy) + span + 1):
                apart = gap(state.cell_position((i, j)))
                if apart <= max(reach, step * 0.75) and (exact or apart >= 0.25):
                    cells.add((i, j))
        return cells

    def explore(self, subgoal: Subgoal, context: DecisionContext, thought: str,
                towards: float | None = None, prior: Prior | None = None) -> Decision:
        """Head for the best frontier of what the views have seen (the side ``towards``
        first); without sight, or where a frontier's first step is not open, go to the nearest
        unvisited place, preferring the way the instruction hints at (or ``towards``), else
        backtrack along the map to its frontier."""
        state = context.map
        step = self.search.step(state, towards, context.steps_left, prior)
        if step is not None and step.path:
            self.last = None
            return self.make(f"{thought} {step.note}",
                             Action(ActionKind.BACKTRACK, step.path[-1], step.path), ())
        candidate = state.candidate(step.place) if step and step.place is not None else None
        if step is not None and candidate is not None and self.open(candidate, state):
            return self.move(candidate, context, f"{thought} {step.note}")
        fresh = [c for c in self.open_ways(state) if not c.visited]
        if fresh:
            if towards is not None:
                best = min(fresh, key=lambda c: (abs(heading_difference(c.heading, towards)),
                                                 -min(c.free_distance, 5.0)))
            else:
                order = preferred_directions(subgoal.hints)
                best = min(fresh, key=lambda c: (order.index(c.direction),
                                                 -min(c.free_distance, 5.0)))
            return self.move(best, context, thought)
        frontier = state.frontier()
        if frontier:
            place = frontier[0]
            path = state.shortest_path(state.current, place)
            assert path is not None  # the frontier is what the map can reach
            self.last = None
            return self.make(
                f"{thought} Nothing new is reachable from here (a dead end), so I backtrack "
                f"along the map to unvisited place {place} ({len(path) - 1} steps).",
                Action(ActionKind.BACKTRACK, place, path), ())
        return self.stop(f"{thought} There is nowhere left to explore; I stop.")


def preferred_directions(hints: Iterable[str]) -> list[Direction]:
    hints = tuple(hints)
    if "turn_left" in hints:
        return [Direction.LEFT, Direction.FRONT, Direction.RIGHT, Direction.BACK]
    if "turn_right" in hints:
        return [Direction.RIGHT, Direction.FRONT, Direction.LEFT, Direction.BACK]
    return [Direction.FRONT, Direction.LEFT, Direction.RIGHT, Direction.BACK]
