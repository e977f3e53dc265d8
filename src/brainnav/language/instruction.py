"""Parse a navigation instruction into ordered subgoals, with words and rules only (no model).

The rule decision centre reads an instruction as a sequence of clauses ("..., then ...",
"... and finally ...") and grounds each clause to one of four kinds of subgoal:

* REACH an object: "find a blue trash can", "walk to the cabinet on the left front side";
* go BETWEEN two objects: "move in between the box and the chair";
* FOLLOW a person: "find a person and follow them";
* carry out literal MOTIONS: "move forward, move backward, turn left, and stop".

Route phrases ("walk down the hallway", "pass by a room", "avoid the obstacle", and a turn that
leads into a target: "turn right and enter the main door") are not subgoals of their own: they
become hints on the subgoal they lead to.

A distance said in metres stays in metres on the motion (``MotionCommand.distance_m``): the
robot's step length turns it into steps when the decision centre acts on it. A target clause
that holds a word where a noun stands and that nothing grounds ("go to the printer near the
window") is refused with that word named, never read as the part it understands.

All string work happens on a same-length normalised copy of the instruction, so clause and
noun-phrase texts are cut from the original with its casing kept.
"""

from __future__ import annotations

from dataclasses import dataclass

from brainnav import ontology as vocab
from brainnav.errors import UsageError
from brainnav.language.build import build
from brainnav.language.clause import analyse
from brainnav.language.split import split
from brainnav.language.words import normalise
from brainnav.types import Subgoal, TargetSpec

# ------------------------------------------------------------------------------ API
EXAMPLES = ("'find a blue trash can', 'walk to the cabinet on the left front side', "
             "'move in between the box and the chair', 'find a person and follow them', "
             "'move forward, turn left, and stop'")


def help() -> str:
    objects = ", ".join(vocab.describe_category(c) for c in vocab.CATEGORY_NAMES)
    return (f"I understand objects ({objects}), colours, 'between' two objects, following a "
            f"person, and motions (move forward/backward, turn left/right/around, stop); "
            f"for example {EXAMPLES}")


@dataclass(frozen=True, slots=True)
class ParsedInstruction:
    """An instruction and the ordered subgoals it was read as."""

    text: str
    subgoals: tuple[Subgoal, ...]

    def describe(self) -> str:
        return "; ".join(f"{i + 1}. {g.describe()}" for i, g in enumerate(self.subgoals))

    @property
    def targets(self) -> tuple[TargetSpec, ...]:
        """Every object the instruction names, in order."""
        return tuple(t for g in self.subgoals for t in g.targets)


def parse(text: str) -> ParsedInstruction:
    """Read ``text`` as ordered subgoals; raise :class:`UsageError` when it grounds nothing."""
    if not isinstance(text, str) or not text.strip():
        raise UsageError(f"the instruction is empty; {help()}")
    norm = normalise(text)
    clauses = [c for s, e in split(norm) for c in analyse(norm, text, s, e)]
    unknown = [w for c in clauses for w in c.unknown]
    if unknown:
        words = ", ".join(f"'{w}'" for w in dict.fromkeys(unknown))
        raise UsageError(f"cannot ground {words} in the instruction {text.strip()!r}; {help()}")
    drafts = build(clauses)
    if not drafts:
        raise UsageError(f"the instruction {text.strip()!r} names no object, person or motion "
                         f"I can act on; {help()}")
    subgoals = tuple(
        Subgoal(kind=d.kind, text=text[d.start:d.end].strip(" ,.;:!?"),
                targets=tuple(d.targets),
                motions=tuple(d.motions), hints=tuple(d.hints))
        for d in drafts)
    return ParsedInstruction(text=text, subgoals=subgoals)


def parse_instruction(text: str) -> tuple[Subgoal, ...]:
    """The ordered subgoals of a navigation instruction (see the module doc for the rules).

    >>> [g.describe() for g in parse_instruction("Find a person and follow them.")]
    ['find and follow person']
    """
    return parse(text).subgoals


__all__ = ["ParsedInstruction", "parse", "parse_instruction"]
