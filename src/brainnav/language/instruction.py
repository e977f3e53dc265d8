"""Parse a navigation instruction into ordered subgoals, with words and rules only (no model).

The rule decision center reads an instruction as a sequence of clauses ("..., then ...",
"... and finally ...") and grounds each clause to a kind of subgoal:

* REACH an object: "find a blue trash can", "walk to the cabinet on the left front side",
  "go wait by the printer", "the second door on the left", "the table at the far end";
* go BETWEEN two objects: "move in between the box and the chair";
* FOLLOW a person: "find a person and follow them";
* PASS an object and carry on beyond it: "pass the sofa", "walk 3 metres past the door";
* keep going ALONG the way until a target or the end: "follow the wall until you reach the
  end of the hallway", "keep going down the corridor until you reach the printer";
* STOP where it is: "wait here" (after reaching something a stop adds nothing);
* carry out literal MOTIONS: "move forward, move backward, turn left, and stop".

Route phrases ("walk down the hallway", "pass by a room", "avoid the obstacle", and a turn that
leads into a target: "turn right and enter the main door") that lead to a target are not
subgoals of their own: they become hints on the subgoal they lead to.

A distance said in metres stays in metres (``MotionCommand.distance_m``, ``Subgoal.distance_m``):
the robot's step length turns it into steps when the decision center acts on it. A noun phrase
the lexicon does not know is grounded to an ontology kind by the ``grounder`` when one is
given; one that nothing grounds ("go to the flux capacitor") is refused with that phrase named
and the closest kinds offered, never read as the part that was understood.

All string work happens on a same-length normalised copy of the instruction, so clause and
noun-phrase texts are cut from the original with its casing kept. The parts: ``words``
(vocabulary, normalisation), ``patterns``, ``split`` (clauses), ``clause`` (one clause read,
with ``route``, ``targets``, ``motions`` and ``nouns``), ``build`` (clauses to subgoals).
"""

from __future__ import annotations

from dataclasses import dataclass

from brainnav.errors import UsageError
from brainnav.grounding import Grounder, lexical_grounder, suggestions
from brainnav.language.any_order import describe_order, free_order, group_any_order
from brainnav.language.chatter import (
    check_length,
    foreign_language,
    is_talk,
    quantity_warnings,
    talk_words,
)
from brainnav.language.negation import read_clauses
from brainnav.language.reading import Clause
from brainnav.language.repeat import refuse_counting, repeat_visits, times_in
from brainnav.language.spelling import correct
from brainnav.language.split import split
from brainnav.language.subgoal_drafts import Draft, build
from brainnav.language.words import STRUCTURE, normalise
from brainnav.types import Subgoal, SubgoalKind, TargetSpec

#: Where a refusal sends the reader for every word the offline brain knows.
VOCABULARY_POINTER = "`brainnav vocabulary` lists the words I know"


def _help() -> str:
    return (f"say where to go, for example 'find a blue trash can' or 'pass the sofa, then "
            f"turn left' ({VOCABULARY_POINTER})")


def _offer(nouns: list[str], grounder: Grounder) -> str:
    """ "; did you mean 'chair'?" for the nouns with known words near them, else ""."""
    near = {noun: [repr(w) for w in suggestions(noun, grounder)] for noun in dict.fromkeys(nouns)}
    offered = {noun: " or ".join(filter(None, (", ".join(words[:-1]), words[-1])))
               for noun, words in near.items() if words}
    if not offered:
        return ""
    if len(offered) == 1:
        return f"; did you mean {next(iter(offered.values()))}?"
    return "; did you mean " + ", ".join(f"{w} for {n!r}" for n, w in offered.items()) + "?"


def _refusal(text: str, clauses: list[Clause], grounder: Grounder | None) -> UsageError:
    """ "cannot ground 'chiar' in 'find the chiar'; did you mean 'chair'? (...)": one line,
    with only suggestions near in spelling or meaning, and where the whole vocabulary is."""
    parts = []
    for clause in clauses:
        said = list(dict.fromkeys(clause.nouns + clause.unknown))
        if said:
            where = text[clause.start:clause.end].strip(" ,.;:!?")
            room = " (a room: I find objects, not rooms)" if clause.room_goal in said or any(
                w in STRUCTURE for w in said) else ""
            parts.append(f"{', '.join(repr(w) for w in said)} in {where!r}{room}")
    message = "cannot ground " + "; nor ".join(parts)
    message += _offer([n for c in clauses for n in c.nouns], grounder or lexical_grounder())
    note = ""
    if grounder is None or not grounder.semantic:
        # the one place the missing extra costs the user something: say so here
        note = "; by spelling only: pip install 'brainnav[embed]' adds meaning"
    return UsageError(f"{message} ({VOCABULARY_POINTER}{note})")


@dataclass(frozen=True, slots=True)
class ParsedInstruction:
    """An instruction and the ordered subgoals it was read as."""

    text: str
    subgoals: tuple[Subgoal, ...]
    #: every approximation made in reading it (a word set aside, a correction, a rounding)
    warnings: tuple[str, ...] = ()

    def describe(self) -> str:
        return "; ".join(f"{i + 1}. {g}" for i, g in enumerate(describe_order(self.subgoals)))

    @property
    def targets(self) -> tuple[TargetSpec, ...]:
        """Every object the instruction names, in order."""
        return tuple(t for g in self.subgoals for t in g.targets)


def parse(text: str, grounder: Grounder | None = None) -> ParsedInstruction:
    """Read ``text`` as ordered subgoals; raise :class:`UsageError` naming any part it cannot
    ground. ``grounder`` grounds noun phrases the lexicon does not know (None: lexicon only)."""
    if not isinstance(text, str) or not text.strip():
        raise UsageError(f"the instruction is empty; {_help()}")
    check_length(text)
    said_text = text
    text, corrected = correct(text)  # "find the blu chiar": read as "blue chair", and said
    norm, freed = free_order(normalise(text))  # "in any order" is said of the go-tos
    refuse_counting(norm)  # "count the chairs" is no place to go: said, not walked to a chair
    warnings: list[str] = list(corrected)
    clauses, negated = read_clauses(norm, text, split(norm), grounder)
    talk = [c for c in clauses if is_talk(c, norm)]
    said = [c for c in clauses if c not in talk]
    if any(c.nouns or c.unknown for c in said):
        raise _refusal(text, clauses, grounder)
    drafts = build(said)
    if any(c.nouns for c in said):  # a room left as the place to go
        raise _refusal(text, clauses, grounder)
    if not drafts and negated:
        raise UsageError(f"{negated[0]!r} says only where not to go; say where to go as well, "
                         f"e.g. \"don't go to the window; go to the door instead\"")
    if not drafts:
        raise foreign_language(text) or (_refusal(text, clauses, grounder) if talk else
                                         UsageError(f"the instruction {text.strip()!r} names "
                                                    f"no object, person or motion I can act "
                                                    f"on; {_help()}"))
    warnings += [f"ignored {', '.join(repr(w) for w in talk_words(c))} in "
                 f"{text[c.start:c.end].strip()!r}: not a place, object or motion" for c in talk]
    # "go to the window twice": visits with a return between them, said as a warning
    times = [times_in(norm, text, d.start, d.end) if d.kind is SubgoalKind.REACH and d.targets
             else None for d in drafts]
    warnings += quantity_warnings(norm, text, [(d.start, d.end, d.kind is SubgoalKind.MOTIONS
                                                or t is not None)
                                               for d, t in zip(drafts, times, strict=True)])
    # "visit the sofa and the door, in any order": one group, visited the shortest way round
    grouped, loose = group_any_order([_subgoal(text, d) for d in drafts],
                                     freed, [(d.start, d.end) for d in drafts])
    subgoals, visits = repeat_visits(grouped, times)
    return ParsedInstruction(text=said_text, subgoals=tuple(subgoals),
                             warnings=tuple(warnings + loose + visits))


def _subgoal(text: str, draft: Draft) -> Subgoal:
    return Subgoal(kind=draft.kind, text=text[draft.start:draft.end].strip(" ,.;:!?"),
                   targets=tuple(draft.targets), motions=tuple(draft.motions),
                   hints=tuple(draft.hints), distance_m=draft.distance_m)


def parse_instruction(text: str, grounder: Grounder | None = None) -> tuple[Subgoal, ...]:
    """The ordered subgoals of a navigation instruction (see the module doc for the rules).

    >>> [g.describe() for g in parse_instruction("Find a person and follow them.")]
    ['find and follow person']
    """
    return parse(text, grounder).subgoals


__all__ = ["ParsedInstruction", "parse", "parse_instruction"]
