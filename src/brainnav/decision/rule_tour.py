"""Which of the go-tos said "in any order" comes next: the shortest tour over what is known.

A group (:attr:`brainnav.types.Subgoal.group`) is visited one go-to at a time. Before each
step of one, every member of the group not yet visited is grounded in memory; over those
whose place is known, every order is tried (a group is a handful: at most
:data:`MAX_EXACT` members are permuted, more are taken nearest first), the first leg costed
by the way over the map from here (A* over the free-space belief, in steps), the legs between
two targets by their straight distance. Members not seen yet come last, whatever the order:
the search for them goes on while walking to the others, since memory keeps everything seen.
The current member is kept unless another order is shorter by more than
:data:`SWITCH_MARGIN` steps, so two nearly equal tours do not make the robot dither.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import pairwise, permutations

from brainnav.types import Subgoal

#: Members permuted exactly (6! orders); beyond, nearest neighbour from here.
MAX_EXACT = 6
#: Steps by which another order must be shorter before the member under way is dropped.
SWITCH_MARGIN = 1.0

Position = tuple[float, float]


@dataclass(frozen=True, slots=True)
class TourChoice:
    member: int  # the subgoal index to pursue now
    order: tuple[int, ...]  # the known members in the order chosen, ``member`` first
    steps: float  # the tour's length over the known members, in steps


def group_members(subgoals: Sequence[Subgoal], index: int) -> list[int]:
    """The consecutive subgoals from ``index`` in the same any-order group (``[index]`` for
    a subgoal said in order)."""
    group = subgoals[index].group
    if not group:
        return [index]
    members = [index]
    while members[-1] + 1 < len(subgoals) and subgoals[members[-1] + 1].group == group:
        members.append(members[-1] + 1)
    return members


def choose(current: int, known: dict[int, Position], here: Position,
           steps_from_here: Callable[[int], float], step_length: float) -> TourChoice | None:
    """The member to pursue now, among ``known`` (member -> remembered position); None when
    none is known (keep searching for ``current``)."""
    if not known:
        return None
    first_leg = {m: steps_from_here(m) for m in known}

    def length(order: Sequence[int]) -> float:
        total = first_leg[order[0]]
        for a, b in pairwise(order):
            total += math.dist(known[a], known[b]) / step_length
        return total

    members = sorted(known)
    if len(members) <= MAX_EXACT:
        orders = list(permutations(members))
    else:  # nearest neighbour from each possible first member
        orders = [_nearest_chain(first, known) for first in members]
    best = min(orders, key=lambda o: (length(o), o))
    kept = [o for o in orders if o[0] == current]
    if kept:
        mine = min(kept, key=lambda o: (length(o), o))
        if length(mine) <= length(best) + SWITCH_MARGIN:
            best = mine
    return TourChoice(best[0], tuple(best), length(best))


def _nearest_chain(first: int, known: dict[int, Position]) -> tuple[int, ...]:
    chain, left = [first], set(known) - {first}
    while left:
        nxt = min(left, key=lambda m: (math.dist(known[chain[-1]], known[m]), m))
        chain.append(nxt)
        left.remove(nxt)
    return tuple(chain)


def bring_forward(subgoals: tuple[Subgoal, ...], index: int, member: int
                  ) -> tuple[Subgoal, ...]:
    """The subgoals with ``member`` moved to ``index`` (the others of the group after it,
    in their order)."""
    if member == index:
        return subgoals
    items = list(subgoals)
    chosen = items.pop(member)
    items.insert(index, chosen)
    return tuple(items)
