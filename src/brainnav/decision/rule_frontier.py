"""The rule brain's search: to the frontier of what its views have seen.

While the target is not in sight, each step scores every frontier of the map's sight
(:meth:`MapState.sight_frontiers`) by its view gain (the unseen cells a look from it would
cross; :func:`brainnav.mapping.frontier.view_gain`) over the steps to it (to STEP_EXPONENT),
more for one on the side the words point to and for one beside things close in meaning to
the target (:mod:`brainnav.decision.rule_semantic`'s prior), and keeps the frontier it chose
last while that stays nearly as good (so it does not dither between two). The way there starts
with one BACKTRACK decision over places already visited when it can (the paper's backtracking: one
decision, however many places), else one move. Without sight (a vision model's words) or with
nothing left unseen, the caller explores the old way: unvisited places, then backtracking.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from brainnav.decision.rule_semantic import Prior
from brainnav.mapping import MapState
from brainnav.mapping.coordinates import Cell
from brainnav.mapping.frontier import Frontier
from brainnav.types import heading_difference, heading_of

#: Added to a frontier's steps in its score: near frontiers are not overrated.
STEP_OFFSET = 2.0
#: A frontier's score is its gain over (steps + STEP_OFFSET) to this power: under 1, a big
#: unseen room a few steps farther beats a corner nearby. 0.7 against 1.0 (gain per step):
#: val 73.3 -> 75.8, generated:20@50000 69.2 -> 69.2, generated:20@3330000 67.5 -> 71.7 (17
#: episodes won, 9 lost of 360); 1.5 lost 4 points on val, 0.5 was no better than 0.7
STEP_EXPONENT = 0.7
#: How much a frontier straight the way the words point gains (nothing at 90 degrees).
DIRECTION_BONUS = 0.6
#: The frontier chosen last is kept while it scores at least this share of the best.
KEEP_SHARE = 0.7
#: The way planned to a frontier (or a target) before is followed on while it is open and at
#: most this many steps longer than a fresh plan: a belief that changes with the viewpoint
#: (a surface marked from one place, cleared from the next) made the fresh plans flip
#: between two ways, and the robot went back and forth between two places
#: (val-multi-target-002).
PATH_SLACK = 2
#: A frontier whose way first goes back to where the last search step started scores this
#: share: a frontier seen from one place and not the next (a surface marked at its centre
#: from there) otherwise had the robot go back and forth between the two.
RETURN_SHARE = 0.5


@dataclass(frozen=True, slots=True)
class FrontierStep:
    """The first decision towards a frontier: a move to a candidate place, or a BACKTRACK
    along ``path`` (visited places, the current one first)."""

    note: str
    place: int | None = None
    path: tuple[int, ...] = ()


#: A rule in place of the gain score: (the frontiers found, nearest first; the one chosen
#: last, while it is still among them) -> the one to head for. The ``frontier`` baselines'
#: (:mod:`brainnav.baselines.frontier`): the nearest, or a random one.
Choose = Callable[[list[Frontier], Frontier | None], Frontier]


class FrontierSearch:
    """Chooses a frontier each step, keeping the last one while it stays nearly as good."""

    def __init__(self, choose: Choose | None = None) -> None:
        self.choose = choose
        self.goal: Cell | None = None
        self.path: tuple[Cell, ...] = ()
        self.came_from: Cell | None = None  # where the last search step started

    def reset(self) -> None:
        self.goal = None
        self.path = ()
        self.came_from = None

    def step(self, state: MapState, towards: float | None,
             steps_left: int | None = None, prior: Prior | None = None
             ) -> FrontierStep | None:
        """The first decision towards the best frontier (of those reachable in the steps
        left, while any is); None without sight, or when no frontier is left (or its first
        step is no candidate of this place)."""
        if not state.has_coordinates:
            return None
        found = state.sight_frontiers()
        if not found:
            self.reset()
            return None
        places = places_by_cell(state)
        if steps_left is not None:
            found = [f for f in found if _decisions(f, places) <= steps_left] or found
        if self.choose is None:
            best = self._choose(found, state, towards, places, prior)
        else:
            best = self.choose(found, next((f for f in found if f.cell == self.goal), None))
        self.came_from = best.path[0]
        best = _planned(best, state)
        if best.cell == self.goal:
            best = replace(best, path=path_to_follow(self.path, best.path, state))
        self.goal, self.path = best.cell, best.path
        note = (f"The nearest unseen space worth a look is {best.steps} steps away "
                f"(a look from there would cross {best.view or best.gain} unseen cells).")
        back = backtrack_over_visited(best.path, places)
        if back:
            return FrontierStep(f"{note} I go back over places I have been to place "
                                f"{back[-1]} ({len(back) - 1} steps) on the way there.",
                                path=back)
        candidate = state.candidate_at(best.path[1])
        return None if candidate is None else FrontierStep(note, place=candidate.place)

    def _choose(self, found: list[Frontier], state: MapState, towards: float | None,
                places: dict[Cell, int], prior: Prior | None = None) -> Frontier:
        here = (state.pose.x, state.pose.y)

        def score(frontier: Frontier) -> float:
            # frontiers made without a view gain (a caller's own) score by the square's
            value = (frontier.view or frontier.gain) / \
                float((frontier.steps + STEP_OFFSET) ** STEP_EXPONENT)
            if self.came_from is not None and first_stop(frontier.path, places) == \
                    self.came_from:
                value *= RETURN_SHARE
            if towards is not None:
                x, y = state.cell_position(frontier.cell)
                off = heading_difference(heading_of(x - here[0], y - here[1]), towards)
                value *= 1.0 + DIRECTION_BONUS * max(0.0, math.cos(math.radians(off)))
            if prior is not None:
                value *= prior(state.cell_position(frontier.cell))
            return value

        best = max(found, key=score)
        kept = next((f for f in found if f.cell == self.goal), None)
        if kept is not None and score(kept) >= KEEP_SHARE * score(best):
            return kept
        return best


def _planned(frontier: Frontier, state: MapState) -> Frontier:
    """The frontier with the map's planned way to it (A*: it keeps out of tight cells, where
    a turn sweeps into a wall) in place of the search's first-found one, when that one turns
    in a tight cell and the planned one is no longer."""
    if not state.turns_tight(frontier.path):
        return frontier
    planned = state.route(frontier.path[0], [frontier.cell])
    if planned is None or len(planned) > len(frontier.path):
        return frontier
    return replace(frontier, path=tuple(planned))


def path_to_follow(before: Sequence[Cell], fresh: Sequence[Cell], state: MapState
              ) -> tuple[Cell, ...]:
    """The rest of the way planned ``before`` from where the robot is (the first cell of
    ``fresh``), while it is open and at most PATH_SLACK steps longer; else ``fresh``."""
    here = fresh[0]
    if here in before:
        rest = tuple(before[before.index(here):])
        if len(rest) <= len(fresh) + PATH_SLACK and state.path_open(rest):
            return rest
    return tuple(fresh)


def first_stop(path: Sequence[Cell], places: dict[Cell, int]) -> Cell:
    """Where the first decision along ``path`` ends: a BACKTRACK's last visited place, or
    the next cell."""
    walked = visited_prefix(path, places)
    return path[walked] if walked >= 2 else path[min(1, len(path) - 1)]


def backtrack_over_visited(path: Sequence[Cell], places: dict[Cell, int]
                           ) -> tuple[int, ...]:
    """The visited places one BACKTRACK takes along ``path`` (the current one first), or
    none when the way does not start over at least two of them."""
    walked = visited_prefix(path, places)
    return tuple(places[c] for c in path[:walked + 1]) if walked >= 2 else ()


def visited_prefix(path: Sequence[Cell], places: dict[Cell, int]) -> int:
    """How far along ``path`` (cells, the robot's first) one BACKTRACK goes: over visited
    places from the first."""
    walked = 0
    while walked + 1 < len(path) and path[walked + 1] in places:
        walked += 1
    return walked


def _decisions(frontier: Frontier, places: dict[Cell, int]) -> int:
    """Decision steps to stand on a frontier: one BACKTRACK over visited places, then a
    move per cell."""
    walked = visited_prefix(frontier.path, places)
    return frontier.steps - walked + 1 if walked >= 2 else frontier.steps


def places_by_cell(state: MapState) -> dict[Cell, int]:
    """Visited places by their cell (the current one included)."""
    return {state.cell_of(*p.position): p.id for p in state.places
            if p.visited and p.position is not None}
