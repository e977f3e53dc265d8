"""Go-tos said "in any order": "visit the sofa and the door, in any order".

Only an explicit phrase frees the order ("in any order", "in whatever order", "the order does
not matter", "whichever first"): a plain list ("go to the chair and the door") or a sequence
("first ..., then ...") keeps the order it was said in, as a task written that way judges it.
The go-tos of the sentence that says it form one group (:attr:`Subgoal.group`); the decision
center visits a group in the order with the shortest way through what its map knows.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from dataclasses import dataclass

from brainnav.types import Subgoal, SubgoalKind

ANY_ORDER = re.compile(
    r"\b(?:in\s+(?:any|whatever|whichever|either|no\s+(?:particular|special|set|fixed))"
    r"\s+order|(?:the\s+)?order\s+(?:does|is)\s*n(?:o|'|\s)?t\s+(?:matter|important)|"
    r"(?:it\s+)?does\s*n(?:o|'|\s)?t\s+matter\s+(?:in\s+)?which"
    r"\s+(?:order|(?:one\s+)?first)|whichever\s+(?:one\s+)?(?:(?:is|comes)\s+)?"
    r"(?:first|closer|closest|nearer|nearest)(?:\s+first)?|"
    r"do\s*n(?:o|'|\s)?t\s+(?:mind|care)\s+(?:about\s+)?(?:the\s+order|(?:in\s+)?which\s+"
    r"(?:order|(?:one\s+)?first))|any\s+order\s+(?:is|will\s+do))\b")
#: Where a sentence ends: the group is the go-tos of the sentence the phrase is in.
_SENTENCE = re.compile(r"[.!?;]+(?:\s|$)")


@dataclass(frozen=True, slots=True)
class OrderFreed:
    """A sentence that frees the order of its go-tos, and the one before it (what a phrase
    said on its own, "Find a chair and a bin. The order does not matter.", refers to)."""

    sentence: tuple[int, int]
    before: tuple[int, int] | None


def free_order(norm: str) -> tuple[str, list[OrderFreed]]:
    """``norm`` with each any-order phrase blanked (same length: it is no place to go, and
    its words are no target), and the sentences that said one."""
    freed: list[OrderFreed] = []
    start, before = 0, None
    for end in [m.end() for m in _SENTENCE.finditer(norm)] + [len(norm)]:
        if start < end and ANY_ORDER.search(norm, start, end):
            freed.append(OrderFreed((start, end), before))
        if start < end:
            before = (start, end)
        start = end
    blanked = ANY_ORDER.sub(lambda m: " " * len(m.group()), norm)
    return blanked, freed


def group_any_order(subgoals: Sequence[Subgoal], freed: Sequence[OrderFreed],
                    where: Sequence[tuple[int, int]]) -> tuple[list[Subgoal], list[str]]:
    """Mark the consecutive plain go-tos (``where``: each subgoal's span) of each sentence
    that frees their order as one group (the sentence before, for a phrase said on its
    own); the warnings for one that says it of fewer than two."""
    out = list(subgoals)
    warnings: list[str] = []
    for number, said in enumerate(freed, start=1):
        members = _members(subgoals, where, said.sentence)
        if not any(_inside(span, said.sentence) for span in where) and said.before:
            members = _members(subgoals, where, said.before)
        if len(members) < 2 or members != list(range(members[0], members[-1] + 1)):
            warnings.append("'in any order' needs two or more places to go to in a row; "
                            "I keep the order as said")
            continue
        for i in members:
            out[i] = dataclasses.replace(out[i], group=number)
    return out, warnings


def _inside(span: tuple[int, int], sentence: tuple[int, int]) -> bool:
    return sentence[0] <= span[0] and span[1] <= sentence[1]


def _members(subgoals: Sequence[Subgoal], where: Sequence[tuple[int, int]],
             sentence: tuple[int, int]) -> list[int]:
    return [i for i, span in enumerate(where)
            if _inside(span, sentence) and _visitable(subgoals[i])]


def _visitable(subgoal: Subgoal) -> bool:
    """A go-to to one object that can come before or after another."""
    return subgoal.kind is SubgoalKind.REACH and len(subgoal.targets) == 1


def describe_order(subgoals: Sequence[Subgoal]) -> list[str]:
    """Each subgoal's words, "(any order)" after the members of a group."""
    return [s.describe() + (" (any order)" if s.group else "") for s in subgoals]
