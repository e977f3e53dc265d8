"""The two working values of the rule parser: a clause being read, and what it was read as."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Literal

from brainnav.types import MotionCommand, SubgoalKind, TargetSpec

#: How strongly a route clause says "keep going along": "follow the wall" is a subgoal of its
#: own when no target follows; "down the hallway" only describes the way to the next target.
AlongKind = Literal["", "corridor", "explicit"]


@dataclass
class Clause:
    start: int  # span in the normalised text
    end: int
    # "preamble", "target", "follow_ref", "motion", "route", "along", "context" (tells where
    # something is), "find_ref" ("go find it"), "empty", "unknown"
    kind: str
    subgoal_kind: SubgoalKind | None = None
    targets: list[TargetSpec] = field(default_factory=list)
    motions: list[MotionCommand] = field(default_factory=list)
    hints: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)  # words nothing accounts for
    nouns: list[str] = field(default_factory=list)  # noun phrases nothing grounds
    inline: bool = False  # cut out of a target clause ("turn left at the bookshelf")
    along: AlongKind = ""
    distance_m: float | None = None  # "walk 3 metres past the door", "for 5 metres"
    room_goal: str | None = None  # "go to the kitchen": a room as the place to go
    #: "go to the kitchen", "in the kitchen", "go into the lab": the room ("room:kitchen")
    #: the clause takes the robot to or places it in, where the next target then stands
    room_in: str | None = None


class Work:
    """A clause with the parts already understood blanked out, so later rules skip them."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.masked = text
        #: words before a noun that are part of its description ("coffee" in "coffee table"),
        #: by position: the noun phrase keeps them as attributes
        self.describing: dict[int, str] = {}

    def claim(self, start: int, end: int) -> None:
        self.masked = self.masked[:start] + "\x00" * (end - start) + self.masked[end:]

    def take(self, pattern: re.Pattern[str]) -> list[re.Match[str]]:
        found = [m for m in pattern.finditer(self.masked) if m.end() > m.start()]
        for m in found:
            self.claim(m.start(), m.end())
        return found

    def take_at(self, pattern: re.Pattern[str], at: int) -> re.Match[str] | None:
        """``pattern`` matched right at ``at`` (claimed), or None."""
        m = pattern.match(self.masked, at)
        if m is None or m.end() <= m.start():
            return None
        self.claim(m.start(), m.end())
        return m
