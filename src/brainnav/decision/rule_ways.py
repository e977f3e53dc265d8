"""The rule brain's PASS and ALONG: go by something and carry on beyond it; keep going the
way the subgoal began until a target is reached (or seen), or the way ahead ends."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from brainnav.decision.base import DecisionContext
from brainnav.decision.rule_moves import Moves
from brainnav.mapping import Candidate
from brainnav.memory import RememberedObject
from brainnav.types import Decision, Pose, Subgoal, heading_difference, heading_vector

#: A candidate this close to the way's heading goes straight on (degrees).
STRAIGHT = 45.0


@dataclass
class Progress:
    """Where a subgoal began and how far it has come (reset when the next subgoal starts)."""

    start: Pose
    heading: float  # the way of travel: the heading the subgoal began with, or since passing
    passed_at: tuple[float, float] | None = None  # PASS: the object passed (or where)
    steps: int = 0  # ALONG: moves made along the way
    surveyed: bool = False  # "the far end": the way on has been walked to its end first


@dataclass(frozen=True, slots=True)
class WaySettings:
    pass_radius: float = 1.2  # an object this close counts as passed
    abreast_radius: float = 2.0  # ... or this close and beside or behind the robot
    beyond_steps: int = 2  # steps carried on beyond a passed object when no distance is said
    along_max_steps: int = 40  # an ALONG with no end in sight gives up after this many moves


Distance = Callable[[RememberedObject], float]


def straight_on(moves: Moves, context: DecisionContext, heading: float) -> Candidate | None:
    ahead = [c for c in moves.open_ways(context.map)
             if abs(heading_difference(c.heading, heading)) < STRAIGHT]
    return min(ahead, key=lambda c: abs(heading_difference(c.heading, heading)), default=None)


def _beyond(subgoal: Subgoal, step_length: float, settings: WaySettings) -> float:
    if subgoal.distance_m:
        return subgoal.distance_m
    steps = next((int(h.rsplit("_", 1)[1]) for h in subgoal.hints
                  if h.startswith("beyond_steps_")), settings.beyond_steps)
    return steps * step_length


def pursue_pass(subgoal: Subgoal, obj: RememberedObject | None, progress: Progress,
                context: DecisionContext, moves: Moves, distance: Distance,
                settings: WaySettings, prefix: str) -> Decision | None:
    """Reach the object (or come abreast of it), then carry on beyond it in the direction of
    travel by the distance said, or a couple of steps; None when done."""
    spec = subgoal.targets[0]
    here = (context.pose.x, context.pose.y)
    if progress.passed_at is None:
        if obj is None:
            # "go past the storage room": search on along the way of travel
            return moves.explore(subgoal, context, f"{prefix} I have not seen the "
                                 f"{spec.describe()} yet, so I explore along the way.",
                                 progress.heading)
        gap = distance(obj)
        beside = obj.position is not None and abs(context.pose.bearing_to(*obj.position)) >= 70
        if gap > settings.pass_radius and not (beside and gap <= settings.abreast_radius):
            return moves.approach(obj.position, obj, context, f"{prefix} I see the "
                                  f"{spec.describe()} about {gap:.1f} m away and go by it.",
                                  subgoal)
        # beyond is measured from the object itself where memory knows where it stands
        progress.passed_at = obj.position or here
        progress.heading = context.pose.heading
    beyond = _beyond(subgoal, context.step_length, settings)
    fx, fy = heading_vector(progress.heading)
    gone = (here[0] - progress.passed_at[0]) * fx + (here[1] - progress.passed_at[1]) * fy
    if gone >= beyond - context.step_length / 2:
        return None
    way = straight_on(moves, context, progress.heading)
    if way is None:  # the way on is blocked: as far past it as it goes
        return None
    return moves.move(way, context, f"{prefix} I have passed the {spec.describe()}; I carry "
                      f"on {beyond - gone:.1f} m beyond it.")


def pursue_along(subgoal: Subgoal, obj: RememberedObject | None, progress: Progress,
                 context: DecisionContext, moves: Moves, distance: Distance,
                 settings: WaySettings, reach_distance: float, prefix: str) -> Decision | None:
    """Keep going along the way (straight on first; round a bend of a wall or corridor)
    until the target is reached, or seen ("until you see"), or the way ends; None when done."""
    spec = subgoal.targets[0] if subgoal.targets else None
    if spec is not None and obj is not None:
        if "until_seen" in subgoal.hints:
            return None
        gap = distance(obj)
        if gap <= reach_distance:
            return None
        return moves.approach(obj.position, obj, context, f"{prefix} I see the "
                              f"{spec.describe()} about {gap:.1f} m ahead and head for it.",
                              subgoal)
    gone = math.dist((context.pose.x, context.pose.y), (progress.start.x, progress.start.y))
    if subgoal.distance_m and gone >= subgoal.distance_m - context.step_length / 2:
        return None
    looking = f" looking for the {spec.describe()}" if spec else ""
    if progress.steps < settings.along_max_steps:
        way = straight_on(moves, context, progress.heading)
        if way is None and (spec is not None or {"wall", "corridor"} & set(subgoal.hints)):
            way = _bend(moves, context, progress.heading)
            if way is not None:
                progress.heading = way.heading
        if way is not None:
            progress.steps += 1
            return moves.move(way, context, f"{prefix} I keep going along the way{looking} "
                              f"({gone:.1f} m so far).")
    if spec is not None:  # the way ended and the target is not in sight: search for it
        return moves.explore(subgoal, context, f"{prefix} The way ends and I have not seen the "
                             f"{spec.describe()}; I explore.")
    return None


def _bend(moves: Moves, context: DecisionContext, heading: float) -> Candidate | None:
    """The one new way to a side where the way ahead ends (a bend, not a junction)."""
    sides = [c for c in moves.open_ways(context.map) if not c.visited
             and STRAIGHT <= abs(heading_difference(c.heading, heading)) <= 180 - STRAIGHT]
    return sides[0] if len(sides) == 1 else None
