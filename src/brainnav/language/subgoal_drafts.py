"""Analysed clauses become subgoal drafts.

Route phrases join the target they lead to ("walk down the hallway to the bin"); motions run
together; "find a person ... follow them" becomes one FOLLOW; a way to keep going that leads
to no target ("follow the wall", "walk down the hallway, then turn left") is an ALONG of its
own; a "stop" after reaching something adds nothing (reaching ends in a stop), after motions
it is the last motion, and anywhere else it is a STOP of its own.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from brainnav.language.clause import LEAVING, PERSON
from brainnav.language.motions import TURNS
from brainnav.language.reading import Clause
from brainnav.types import MacroAction, MotionCommand, SubgoalKind, TargetSpec

_ONE_PER_TARGET = (SubgoalKind.REACH, SubgoalKind.PASS)
_STOP_ONLY = [MotionCommand(MacroAction.STOP)]


@dataclass
class Draft:
    kind: SubgoalKind
    start: int
    end: int
    clause: int  # index of the last clause it took
    targets: list[TargetSpec] = field(default_factory=list)
    motions: list[MotionCommand] = field(default_factory=list)
    hints: list[str] = field(default_factory=list)
    distance_m: float | None = None


def leads_to_target(clauses: list[Clause], index: int) -> bool:
    """Whether the next clause that is not a route phrase names a target."""
    for clause in clauses[index + 1:]:
        if clause.kind in ("route", "empty"):
            continue
        return clause.kind in ("target", "follow_ref")
    return False


def dedupe(hints: list[str]) -> list[str]:
    """Repeated route hints say nothing new; repeated turns do (two lefts)."""
    out: list[str] = []
    for hint in hints:
        if hint in out and not hint.startswith("turn_"):
            continue
        out.append(hint)
    return out


def build(clauses: list[Clause]) -> list[Draft]:
    return Builder(clauses).build()


class Builder:
    """Turns analysed clauses into subgoal drafts, one clause kind per method."""

    def __init__(self, clauses: list[Clause]) -> None:
        self.clauses = clauses
        self.drafts: list[Draft] = []
        self.pending: list[Clause] = []  # route phrases waiting for the target they lead to
        self.literal = False  # after "follow these steps:" motions are carried out as said
        self.told: Clause | None = None  # the last clause that told where something is

    def build(self) -> list[Draft]:
        for i, clause in enumerate(self.clauses):
            if clause.kind == "preamble":
                self.literal = True
            elif clause.kind == "route":
                self.pending.append(clause)
            elif clause.kind == "motion":
                self._motion(i, clause)
            elif clause.kind == "follow_ref":
                self._follow_ref(i, clause)
            elif clause.kind == "target":
                self._target(i, clause)
            elif clause.kind == "along":
                self._along(i, clause)
            elif clause.kind == "return":
                for route in self.pending:  # "go to the kitchen and come back": no target
                    if route.room_goal:
                        route.nouns.append(route.room_goal)
                draft = Draft(SubgoalKind.RETURN, clause.start, clause.end, i,
                              targets=list(clause.targets))
                self._take_pending(draft)
                self.drafts.append(draft)
            elif clause.kind == "context":
                self.told = clause if clause.targets else self.told
            elif clause.kind == "find_ref" and self.told is not None:
                # "someone left a blue bike in the storage room, go find it"
                draft = Draft(SubgoalKind.REACH, self.told.start, clause.end, i,
                              targets=list(self.told.targets),
                              hints=self.told.hints + clause.hints)
                self._take_pending(draft)
                self.drafts.append(draft)
        self._finish()
        for draft in self.drafts:
            draft.hints = dedupe(draft.hints)
        return self.drafts

    def _take_pending(self, draft: Draft) -> None:
        if self.pending:
            draft.hints = [h for p in self.pending for h in p.hints] + draft.hints
            outer = [p.start for p in self.pending if not p.inline]
            draft.start = min([draft.start, *outer])
            if draft.distance_m is None:
                draft.distance_m = next((p.distance_m for p in self.pending if p.distance_m),
                                        None)
            self.pending.clear()

    def _flush_along(self, index: int) -> None:
        """Pending ways to keep going that no target follows: an ALONG of their own ("walk
        down the hallway, then turn left")."""
        if any(p.along for p in self.pending):
            draft = Draft(SubgoalKind.ALONG, self.pending[0].start, self.pending[-1].end, index)
            self._take_pending(draft)
            self.drafts.append(draft)

    def _follows_person(self, index: int) -> Draft | None:
        prev = self.drafts[-1] if self.drafts else None
        if (prev and prev.kind in (SubgoalKind.REACH, SubgoalKind.FOLLOW)
                and prev.clause == index - 1
                and len(prev.targets) == 1 and prev.targets[0].category == PERSON):
            return prev
        return None

    def _motion(self, i: int, clause: Clause) -> None:
        single_turn = len(clause.motions) == 1 and clause.motions[0].action in TURNS
        if not self.literal and single_turn and leads_to_target(self.clauses, i):
            # "turn right and enter the main door": the turn says where to look
            clause.hints = [clause.motions[0].action.value]
            self.pending.append(clause)
            return
        self._flush_along(i)
        last = self.drafts[-1] if self.drafts else None
        if clause.motions == _STOP_ONLY and not self.pending:
            if last and last.kind in (SubgoalKind.REACH, SubgoalKind.BETWEEN,
                                      SubgoalKind.RETURN):
                last.end = clause.end  # reaching a target already ends in a stop
                return
            if not (last and last.kind is SubgoalKind.MOTIONS):
                self.drafts.append(Draft(SubgoalKind.STOP, clause.start, clause.end, i))
                return
        if last and last.kind is SubgoalKind.MOTIONS and not self.pending:
            last.motions += clause.motions
            last.end, last.clause = clause.end, i
        else:
            self.drafts.append(Draft(SubgoalKind.MOTIONS, clause.start, clause.end, i,
                                     motions=list(clause.motions)))

    def _follow_ref(self, i: int, clause: Clause) -> None:
        prev = self._follows_person(i)
        if prev:  # "find a person and follow them"
            prev.kind = SubgoalKind.FOLLOW
            prev.end, prev.clause = clause.end, i
            prev.hints += clause.hints
            self._take_pending(prev)
            return
        draft = Draft(SubgoalKind.FOLLOW, clause.start, clause.end, i,
                      targets=list(clause.targets), hints=list(clause.hints))
        self._take_pending(draft)
        self.drafts.append(draft)

    def _along(self, i: int, clause: Clause) -> None:
        draft = Draft(SubgoalKind.ALONG, clause.start, clause.end, i, hints=list(clause.hints),
                      distance_m=clause.distance_m)
        self._take_pending(draft)
        self.drafts.append(draft)

    def _in_room(self, clause: Clause) -> None:
        """ "Go to the kitchen and find the plant", "in the kitchen, find the plant": the room
        a pending clause put the robot in is where the targets stand, as in "the plant in the
        kitchen"; not where their own words place them, nor where the clause leads out of it
        ("..., then find a plant in the hallway"), nor for a person (people walk about)."""
        room = next((p.room_in for p in reversed(self.pending) if p.room_in), None)
        if room is None or any(h in LEAVING for h in clause.hints):
            return
        clause.targets = [t if t.place or t.category == PERSON
                          else dataclasses.replace(t, place=room) for t in clause.targets]

    def _target(self, i: int, clause: Clause) -> None:
        kind = clause.subgoal_kind or SubgoalKind.REACH
        self._in_room(clause)
        prev = self._follows_person(i) if kind is SubgoalKind.FOLLOW else None
        if prev:  # "find the man in red, then follow the man"
            prev.targets = [_merge_person(prev.targets[0], clause.targets[0])]
            prev.kind = SubgoalKind.FOLLOW
            prev.end, prev.clause = clause.end, i
            prev.hints += clause.hints
            return
        if kind not in _ONE_PER_TARGET:
            draft = Draft(kind, clause.start, clause.end, i, targets=list(clause.targets),
                          hints=list(clause.hints), distance_m=clause.distance_m)
            self._take_pending(draft)
            self.drafts.append(draft)
            return
        last = self.drafts[-1] if self.drafts else None
        if (kind is SubgoalKind.REACH and last is not None and last.kind is kind
                and last.targets == clause.targets and not self.pending):
            # "I'm waiting at the door. Come to the door.": one place, said twice
            last.end, last.clause = clause.end, i
            return
        for n, target in enumerate(clause.targets):  # "go to the chair and the table": two
            draft = Draft(kind, clause.start, clause.end, i, targets=[target],
                          hints=list(clause.hints) if n == 0 else [],
                          distance_m=clause.distance_m if n == 0 else None)
            if n == 0:
                self._take_pending(draft)
            self.drafts.append(draft)

    def _finish(self) -> None:
        for clause in self.pending:  # "..., then go to the kitchen": a room is no target
            if clause.room_goal:
                clause.nouns.append(clause.room_goal)
        if not self.pending:
            return
        pending = self.pending
        targets = [d for d in self.drafts if d.kind not in (SubgoalKind.MOTIONS,
                                                            SubgoalKind.STOP)]
        explicit = any(p.along == "explicit" for p in pending)
        if targets and not explicit:
            # route words after the last target still describe the way to it
            last = targets[-1]
            last.hints += [h for p in pending for h in p.hints]
            if last is self.drafts[-1]:
                last.end = max(last.end, pending[-1].end)
            self.pending = []
            return
        self._flush_along(len(self.clauses))
        if not self.pending:
            return
        # nothing to reach: the route phrases' own motions are all there is to do
        motions = [m for p in pending for m in p.motions]
        if motions:
            self.drafts.append(Draft(SubgoalKind.MOTIONS, pending[0].start, pending[-1].end,
                                     len(self.clauses), motions=motions))


def _merge_person(old: TargetSpec, new: TargetSpec) -> TargetSpec:
    return TargetSpec(PERSON, new.colour or old.colour, new.name or old.name,
                      new.relation or old.relation, new.near or old.near, old.text or new.text)
