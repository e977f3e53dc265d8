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

import re
from dataclasses import dataclass, field

from brainnav import ontology as vocab
from brainnav.errors import UsageError
from brainnav.types import MacroAction, MotionCommand, Subgoal, SubgoalKind, TargetSpec

#: Caps on what an instruction may ask: an absurd number is a typo, not a plan to drive for a
#: minute (20 steps, or 10 m, which is 20 steps of the simulator's default 0.5 m).
MAX_COUNT = 20
MAX_DISTANCE_M = 10.0

_TURNS = frozenset({MacroAction.TURN_LEFT, MacroAction.TURN_RIGHT, MacroAction.TURN_AROUND})
_PERSON = "person"


# ------------------------------------------------------------------------------ words
def _wordset(text: str) -> frozenset[str]:
    """A set of words written as one string (easier to read and extend than a list)."""
    return frozenset(text.split())


def _forms(verb: str) -> set[str]:
    """A verb with its -s, -ing and -ed forms (regular spelling is enough here)."""
    stem = verb[:-1] if verb.endswith("e") and not verb.endswith("ee") else verb
    return {verb, verb + "s", verb + "es", stem + "ing", stem + "ed", verb + "d"}


_VERB_BASES = (
    "find", "locate", "walk", "go", "move", "head", "proceed", "navigate", "approach", "look",
    "search", "seek", "stop", "enter", "reach", "get", "turn", "follow", "track", "pass",
    "continue", "keep", "stand", "come", "step", "reverse", "halt", "avoid", "make", "take",
    "cross", "leave", "travel", "drive", "advance", "back", "wait", "stay", "arrive", "return",
    "rotate", "spin", "face", "park", "tail", "chase", "accompany", "identify", "spot", "see",
    "visit", "run", "freeze", "hang", "bear", "veer", "position", "roll", "exit", "do",
    "carry", "perform", "execute", "shadow", "swing", "steer", "check", "drop", "end",
)
_IRREGULAR = ("went", "gone", "made", "took", "taken", "came", "got", "gotten", "kept", "stood",
              "saw", "seen", "ran", "found", "left")
_VERBS: frozenset[str] = frozenset(
    {f for v in _VERB_BASES for f in _forms(v)} | set(_IRREGULAR) - {"left"})

# words that carry no grounding of their own: a clause made only of these is harmless filler
_FILLER: frozenset[str] = _VERBS | _wordset("""
    a an the to toward towards into onto in on at of for by up down over and or then there here
    it its them him her they you your yourself me my i we us our this that these those is are
    be am was were until till when where which who with from near next side way some any one
    once ahead around along through across past so order as just also now again slowly quickly
    carefully all front back left right forward forwards backward backwards straight please
    robot hey first firstly second secondly third thirdly finally lastly after before while if
    can could would will should must need want like let direction little bit more further
    farther directly immediately away other what how about hand steps step times twice thrice
    once metres meters meter metre m paces pace degrees not don't no without anything careful
    safely close closer nearby beside against behind under above below between middle center
    centre point spot location place area position where's it's that's there's thank thanks
    sure okay ok well good great yes ready go
""")

_NUMBERS: dict[str, float] = {
    "a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6,
    "seven": 7, "eight": 8, "nine": 9, "ten": 10, "a couple of": 2, "a few": 3,
    "once": 1, "twice": 2, "thrice": 3,
}
_N = (r"(?:\d+(?:\.\d+)?|one|two|three|four|five|six|seven|eight|nine|ten"
      r"|a\s+couple\s+of|a\s+few|an?)")
_UNIT = r"(?:steps?|paces?|metres?|meters?|m|times)"

_COLOUR_ALT = "|".join(
    re.escape(w).replace(r"\ ", r"\s+")
    for w in sorted(vocab.COLOUR_WORDS, key=len, reverse=True))

# adjectives that may stand between a determiner and the noun ("the big blue bin")
_MODIFIERS: frozenset[str] = frozenset(
    {w for phrase in vocab.COLOUR_WORDS for w in phrase.split()} | _wordset("""
    big small large little tall short plastic old new nearest closest nearby other open closed
    empty round square long wide huge tiny left right front back rear first second third last
    same only single far near"""))
_DETERMINERS = _wordset("the a an that this those these your my some any one")
_LEFT_RIGHT = {"left": "left", "right": "right"}


def _rx(pattern: str) -> re.Pattern[str]:
    return re.compile(pattern, re.VERBOSE)


# ----------------------------------------------------------------------- normalisation
# politeness carries no meaning; it is blanked out (same length) so offsets stay valid
_POLITE = _rx(r"""\b(?:
      go\s+ahead\s+and | please | kindly
    | (?:could|can|would|will)\s+you(?:\s+please)?(?:\s+kindly)?(?:\s+mind)?
    | i\s+(?:want|need)\s+you\s+to | i(?:'d|\s+would)\s+like\s+you\s+to
    | you\s+(?:should|need\s+to|must|have\s+to) | try\s+to | let's
    | thank\s+you | thanks | okay | ok )\b""")

_SENTENCE = re.compile(r"[!?;:]+|\.(?!\d)|\n+")
_CONNECTIVE = _rx(r"""\b(?:
      and\s+then | and\s+after\s+that | and\s+afterwards? | and\s+finally | and\s+lastly
    | and\s+next | after\s+that | after\s+this | afterwards? | then | finally | lastly
    | thereafter | subsequently | once\s+there | once\s+you\s+are\s+there )\b""")
_COMMA = re.compile(r",")
_LEAD = _rx(r"""(?:[\s,]+|\b(?:and|first|firstly|next(?!\s+to\b)|now|also|then|so|second|secondly
                 |third|thirdly|after|lastly|finally)\b)+""")
_TRAIL = _rx(r"(?:[\s,.;:!?]+|\b(?:first|firstly|please|too|now|then|and)\b)+$")
_VERB_ALT = "|".join(sorted(_VERBS, key=len, reverse=True))
_AND_VERB = re.compile(rf"\band\s+(?=(?:{_VERB_ALT})\b)")
_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")


def _normalise(text: str) -> str:
    """Lower case, plain quotes, hyphens as spaces, politeness blanked; same length as text."""
    out = []
    for ch in text:
        low = ch.lower()
        if len(low) != 1:  # a few characters lower-case to two; keep them as they are
            low = ch
        if low in "\u2018\u2019`\u00b4":
            low = "'"
        elif low in "-\u2010\u2011\u2012\u2013\u2014_\"\u201c\u201d\t":
            low = " "
        out.append(low)
    norm = "".join(out)
    return _POLITE.sub(lambda m: " " * len(m.group()), norm)


# -------------------------------------------------------------------------- patterns
_PREAMBLE = _rx(r"""
      \b(?:follow|do|execute|perform|carry\s+out|complete)\s+(?:these|the\s+following|this|my
         |the|following|those)?\s*(?:steps|instructions|directions|commands|moves|movements
         |actions|sequence(?:\s+of\s+\w+)?)\b
    | \b(?:do\s+)?the\s+following\b
    | \bhere\s+(?:is|are)\s+(?:the\s+|your\s+)?(?:steps|instructions|directions)\b""")
_CORRIDOR = _rx(r"""\b(?:(?:down|along|through|across|up|into|in|follow(?:s|ing)?)\s+)?
    (?:the\s+|this\s+|that\s+|a\s+)?(?:hallway|corridor|hall|aisle|passageway|passage
    |walkway)s?\b""")
_ENTER_ROOM = _rx(r"""\b(?:enter(?:s|ing)?|go\s+into|walk\s+into|get\s+into|step\s+into|into)
    \s+(?:the\s+|a\s+|this\s+)?(?:room|lab|laboratory|office|classroom)\b(?!')""")
_EXIT_ROOM = _rx(r"""\b(?:leave|leaving|get\s+out\s+of|go\s+out\s+of|walk\s+out\s+of|out\s+of)
    \s+(?:the\s+|this\s+)?(?:room|lab|laboratory|office|classroom)\b(?!')""")
_PASS = _rx(r"""\b(?:pass(?:es|ing)?(?:\s+by)?|go(?:es|ing)?\s+past|walk(?:s|ing)?\s+past
    |move\s+past|past)\s+(?:the\s+|an?\s+|some\s+|several\s+|two\s+)?""")
_ROOM = _rx(r"(?:rooms?|offices?|labs?|laborator(?:y|ies)|classrooms?)\b(?!')")
_AVOID = _rx(r"""\b(?:avoid(?:s|ing)?|go(?:es|ing)?\s+around|get\s+around|walk(?:s|ing)?\s+around
    |move\s+around|steer\s+clear\s+of|dodge|detour\s+around|bypass|circumvent)
    \s+(?:the\s+|an?\s+|any\s+|all\s+|that\s+|this\s+)?""")
_OBSTACLE = _rx(r"""(?:obstacles?|obstructions?|barriers?|blockages?|collisions?|things?)
    (?:\s+in\s+(?:the|your)\s+way)?\b""")
_FOLLOW = _rx(r"""\b(?:follow(?:s|ing)?|track(?:s|ing)?|tail|chase|shadow|accompany|go\s+after
    |keep\s+up\s+with|walk\s+behind|walk\s+with|stay\s+with|stick\s+with)\b""")
_BETWEEN = _rx(r"""\b(?:(?:in\s+)?(?:the\s+)?(?:middle|midpoint|centre|center)\s+(?:point\s+)?
    (?:between|of)|midway\s+between|halfway\s+between|(?:in\s+)?between)\b""")


def _turn_pattern(side: str) -> re.Pattern[str]:
    return _rx(rf"""\b(?:
          (?:turn|rotate|veer|bear|swing|steer|go|head|move)\s+(?:to\s+)?(?:the\s+|your\s+)?{side}
          (?!\s+(?:front|back|rear|hand|side|corner))
        | (?:make|take|hang|do)\s+a\s+{side}(?:\s+turn)?
        | {side}\s+turn
        | turn\s+(?:by\s+)?90(?:\s+degrees)?\s+(?:to\s+(?:the\s+|your\s+)?)?{side})
        (?:\s+(?P<times>once|twice|thrice|{_N}\s+times))?\b""")


_MOTION_PATTERNS: tuple[tuple[MacroAction, re.Pattern[str]], ...] = (
    (MacroAction.TURN_AROUND, _rx(r"""\b(?:
          (?:turn|spin|rotate|swing)\s+(?:yourself\s+)?(?:a)?round | turn\s+back | turn\s+about
        | (?:make\s+a\s+|do\s+a\s+)?u\s*turn | about\s+face
        | (?:turn|rotate|spin)\s+(?:by\s+)?180(?:\s+degrees)?
        | face\s+the\s+other\s+way)\b""")),
    (MacroAction.TURN_LEFT, _turn_pattern("left")),
    (MacroAction.TURN_RIGHT, _turn_pattern("right")),
)
_LINEAR = _rx(rf"""\b(?:(?:move|go|walk|drive|step|head|advance|proceed|travel|roll|run|continue
        |keep\s+going|keep\s+moving|take|make)\s+)?
    (?:(?P<pre>{_N})\s+(?P<preu>{_UNIT})\s+)?
    (?P<dir>forwards?|ahead|straight(?:\s+ahead|\s+on)?|onwards?|backwards?|back(?:\s+up)?
        |in\s+reverse|reverse)
    (?:\s+(?:by\s+|for\s+)?(?P<post>{_N})\s+(?P<postu>{_UNIT})
        |\s+(?P<times>once|twice|thrice))?\b""")
_FORWARD_ALONE = _rx(r"\b(?:advance|keep\s+going|keep\s+moving|go\s+on|move\s+on)\b")
_STOP = _rx(r"""\b(?:come\s+to\s+a\s+(?:stop|halt)|stop(?:\s+(?:there|here|moving))?|halt
    |freeze|stand\s+still|stay\s+(?:still|put|there|here)|wait(?:\s+(?:there|here))?|park)\b""")

_REL_PRE = r"(?:(?:on|to|at|in|towards?)\s+)?(?:the\s+|your\s+|my\s+)?"
_REL_SIDE = r"(?:\s+(?:hand\s+)?(?:side|corner|direction))?"
_RELATIONS: tuple[tuple[str, re.Pattern[str]], ...] = tuple(
    (name, _rx(rf"\b(?:{body})\b")) for name, body in (
        ("left_front", rf"{_REL_PRE}(?:left\s+front|front\s+left){_REL_SIDE}"),
        ("right_front", rf"{_REL_PRE}(?:right\s+front|front\s+right){_REL_SIDE}"),
        ("left_back", rf"{_REL_PRE}(?:left\s+(?:back|rear)|(?:back|rear)\s+left){_REL_SIDE}"),
        ("right_back", rf"{_REL_PRE}(?:right\s+(?:back|rear)|(?:back|rear)\s+right){_REL_SIDE}"),
        ("left", r"(?:on|to|at|towards?)\s+(?:the\s+|your\s+|my\s+)?left(?:\s+hand)?(?:\s+side)?"
                 r"|left\s+hand\s+side|your\s+left"),
        ("right", r"(?:on|to|at|towards?)\s+(?:the\s+|your\s+|my\s+)?right(?:\s+hand)?(?:\s+side)?"
                  r"|right\s+hand\s+side|your\s+right"),
        ("back", r"behind\s+(?:you|me|us|the\s+robot)"
                 r"|(?:at|to|on)\s+(?:the\s+|your\s+)?(?:back|rear)(?:\s+side)?(?!\s+of)"),
        ("front", r"in\s+front\s+of\s+(?:you|me|us|the\s+robot)"
                  r"|(?:straight\s+)?ahead(?:\s+of\s+(?:you|me|us))?"
                  r"|in\s+front(?!\s+of)|(?:at|to|on)\s+(?:the\s+|your\s+)?front(?:\s+side)?(?!\s+of)"),
    ))

_GARMENT = (r"(?:shirt|t\s+shirt|tshirt|jacket|coat|clothes|clothing|top|dress|sweater|hoodie"
            r"|jumper|outfit|shoes|hat|trousers|pants|uniform)")
_POST_COLOUR = (
    _rx(rf"""\s+(?:(?:who|that|which)\s+(?:is|are)\s+)?(?:(?:dressed|clothed|clad)\s+in|in|wearing
        |coloured|colored|painted)\s+(?:an?\s+|the\s+|all\s+)?(?P<c>{_COLOUR_ALT})
        (?:\s+{_GARMENT})?\b"""),
    _rx(rf"\s+(?:who\s+(?:is\s+)?)?(?:with|has|having)\s+(?:an?\s+|the\s+)?(?P<c>{_COLOUR_ALT})"
        rf"\s+{_GARMENT}\b"),
    _rx(rf"\s+(?:that|which)\s+(?:is|are)\s+(?P<c>{_COLOUR_ALT})\b"),
)
# words after a noun that make a following noun a landmark of it ("the table with a vase")
_QUALIFIER_WORDS = _wordset("""with where that which on near next beside by under behind at
    holding containing having has against in of below above beneath close carrying placed
    sits stands sitting standing""")
_SEPARATOR_WORDS = frozenset({"and", "or", "then", "plus"})
_NEAR_TAIL = _rx(r"""(?:\s+(?:is|are|sits|stands|was))?(?:\s+(?:placed|located|put|kept|standing
    |sitting|resting|lying))?(?:\s+on\s+(?:it|top(?:\s+of\s+it)?))?""")
_AT_LANDMARK = _rx(r"""\s+(?:at|when\s+you\s+(?:reach|get\s+to|see|arrive\s+at)
    |once\s+you\s+(?:reach|get\s+to)|after|upon\s+reaching)\b""")
_PRONOUN = re.compile(r"\b(?:them|him|her|it|that\s+one|this\s+one)\b")


# --------------------------------------------------------------------------- clauses
@dataclass
class _Clause:
    start: int  # span in the normalised text
    end: int
    kind: str  # "preamble", "target", "follow_ref", "motion", "route", "empty", "unknown"
    subgoal_kind: SubgoalKind | None = None
    targets: list[TargetSpec] = field(default_factory=list)
    motions: list[MotionCommand] = field(default_factory=list)
    hints: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)
    inline: bool = False  # cut out of a target clause ("turn left at the bookshelf")


class _Work:
    """A clause with the parts already understood blanked out, so later rules skip them."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.masked = text

    def claim(self, start: int, end: int) -> None:
        self.masked = self.masked[:start] + "\x00" * (end - start) + self.masked[end:]

    def take(self, pattern: re.Pattern[str]) -> list[re.Match[str]]:
        found = [m for m in pattern.finditer(self.masked) if m.end() > m.start()]
        for m in found:
            self.claim(m.start(), m.end())
        return found


def _number(number: str) -> float | None:
    key = re.sub(r"\s+", " ", number)
    value = _NUMBERS.get(key)
    if value is not None:
        return value
    try:
        return float(key)
    except ValueError:
        return None


def _amount(number: str | None, unit: str | None) -> tuple[int, float | None]:
    """(repetitions, metres) from "two steps", "3 metres", "twice": a distance is kept in
    metres (the robot's step length turns it into steps); 1 repetition when nothing is said."""
    value = _number(number) if number else None
    if value is None:
        return 1, None
    if unit is not None and (unit.startswith(("metre", "meter")) or unit == "m") and value > 0:
        return 1, min(value, MAX_DISTANCE_M)
    return max(1, min(round(value), MAX_COUNT)), None


def _times(text: str | None) -> int:
    if not text:
        return 1
    text = re.sub(r"\s+times$", "", text.strip())
    return _amount(text, None)[0]


def _find_motions(work: _Work, linear: bool,
                  mention_starts: frozenset[int] = frozenset()) -> list[tuple[int, int,
                                                                              MotionCommand]]:
    """Motion commands (start, end, command) in the clause; straight moves and stops only when
    ``linear`` (in a target clause "go back to the chair" moves nowhere literally)."""
    found: list[tuple[int, int, MotionCommand]] = []
    for action, pattern in _MOTION_PATTERNS:
        for m in pattern.finditer(work.masked):
            at = len(work.masked) - len(work.masked[m.end():].lstrip(" "))
            if action is not MacroAction.TURN_AROUND and at in mention_starts:
                continue  # "head to the left cabinet": "left" describes the cabinet
            work.claim(m.start(), m.end())
            times = _times(m.groupdict().get("times"))
            found.extend((m.start(), m.end(), MotionCommand(action)) for _ in range(times))
    if linear:
        for m in work.take(_LINEAR):
            d = m.group("dir")
            action = (MacroAction.BACKWARD if d.startswith(("back", "reverse", "in"))
                      else MacroAction.FORWARD)
            n, metres = (_amount(m.group("pre"), m.group("preu")) if m.group("pre")
                         else _amount(m.group("post"), m.group("postu")) if m.group("post")
                         else (_times(m.group("times")), None))
            found.extend((m.start(), m.end(), MotionCommand(action, metres)) for _ in range(n))
        found.extend((m.start(), m.end(), MotionCommand(MacroAction.FORWARD))
                     for m in work.take(_FORWARD_ALONE))
        found.extend((m.start(), m.end(), MotionCommand(MacroAction.STOP))
                     for m in work.take(_STOP))
    found.sort(key=lambda item: item[0])
    return found


def _route_hints(work: _Work, mentions: list[vocab.Mention]) -> tuple[list[tuple[int, str]],
                                                                      set[int]]:
    """Route hints (corridor, rooms, passing, avoiding) and the mentions they use up."""
    hints: list[tuple[int, str]] = []
    used: set[int] = set()
    hints += [(m.start(), "corridor") for m in work.take(_CORRIDOR)]
    hints += [(m.start(), "enter_room") for m in work.take(_ENTER_ROOM)]
    hints += [(m.start(), "exit_room") for m in work.take(_EXIT_ROOM)]
    starts = {m.start: i for i, m in enumerate(mentions)}
    for lead, kind in ((_PASS, "pass"), (_AVOID, "avoid")):
        for m in list(lead.finditer(work.masked)):
            pos = m.end()
            # skip colour words: "pass the red sofa"
            colour = re.match(rf"(?:(?:{_COLOUR_ALT})\s+)*", work.masked[pos:])
            at = pos + (colour.end() if colour else 0)
            if at in starts:
                index = starts[at]
                used.add(index)
                mention = mentions[index]
                work.claim(m.start(), mention.end)
                hints.append((m.start(), "avoid_obstacle" if kind == "avoid"
                              else f"pass_{mention.category}"))
                continue
            follow = (_ROOM if kind == "pass" else _OBSTACLE).match(work.masked, pos)
            if follow:
                work.claim(m.start(), follow.end())
                hints.append((m.start(), "pass_room" if kind == "pass" else "avoid_obstacle"))
    return hints, used


def _unknown_words(work: _Work) -> list[str]:
    words = []
    for m in _WORD.finditer(work.masked):
        word = m.group()
        base = word[:-2] if word.endswith("'s") else word
        if base in _FILLER or word in _FILLER or base.replace(".", "").isdigit():
            continue
        words.append(word)
    return words


#: Words after which a word stands where a noun does: "the printer", "to printers".
_NOUN_LEADS = _DETERMINERS | _wordset("""to toward towards into onto in on at of for by near
    from with beside behind past through across along under above below between around over""")


def _ungrounded_nouns(work: _Work, spans: list[tuple[int, int]]) -> list[str]:
    """Words of a target clause that stand where a noun does ("go to the printer near the
    window": 'printer') and that no object, colour or route word accounts for. Words inside a
    target's own noun phrase, and unknown verbs ("grab the chair"), are not counted."""
    words = list(_WORD.finditer(work.text))
    free = {m.start() for m in _WORD.finditer(work.masked)}  # not claimed by any rule
    unknown: list[str] = []
    for i, m in enumerate(words):
        word = m.group()
        base = word[:-2] if word.endswith("'s") else word
        if (m.start() not in free or any(s <= m.start() < e for s, e in spans)
                or base in _FILLER or word in _FILLER or base in _MODIFIERS
                or base.replace(".", "").isdigit()):
            continue
        # walk back over adjectives and other unknown words to what leads the phrase
        lead = next((w.group() for w in reversed(words[:i])
                     if w.group() not in _MODIFIERS and not (w.start() in free and w.group()
                                                             not in _FILLER)), None)
        if lead in _NOUN_LEADS:
            unknown.append(word)
    return unknown


def _target(work: _Work, group: list[vocab.Mention], relation: str | None,
            offset: int) -> tuple[TargetSpec, int, int]:
    """TargetSpec for a head mention and its landmark; also the noun phrase's span."""
    head = group[0]
    text = work.text
    # walk back over adjectives and one determiner: "the big blue bin", "the lab's main door"
    start = head.start
    modifiers: list[str] = []
    for m in reversed(list(_WORD.finditer(text, 0, head.start))):
        word = m.group()
        if word in _MODIFIERS or word.endswith("'s"):
            modifiers.insert(0, word)
            start = m.start()
            continue
        if word in _DETERMINERS:
            start = m.start()
        break
    colour = vocab.colour_of(" ".join(w for w in modifiers if not w.endswith("'s")))
    end = head.end
    if colour is None:
        for pattern in _POST_COLOUR:
            post = pattern.match(text, head.end)
            if post:
                colour = vocab.colour_of(post.group("c"))
                end = post.end()
                break
    if relation is None:
        sides = [_LEFT_RIGHT[w] for w in modifiers if w in _LEFT_RIGHT]
        relation = sides[-1] if sides else None
    near = None
    if len(group) > 1:
        near = group[1].category
        tail = _NEAR_TAIL.match(text, group[1].end)
        end = max(end, tail.end() if tail else group[1].end)
    spec = TargetSpec(category=head.category, colour=colour, name=head.name, relation=relation,
                      near=near, text="")
    return spec, start + offset, end + offset


def _group_mentions(text: str, mentions: list[vocab.Mention]) -> list[list[vocab.Mention]]:
    """Split mentions into targets, each a head and at most one landmark it is described by."""
    groups: list[list[vocab.Mention]] = []
    for mention in mentions:
        if not groups:
            groups.append([mention])
            continue
        gap = set(_WORD.findall(text[groups[-1][-1].end:mention.start]))
        head = groups[-1][0]
        if gap & _SEPARATOR_WORDS or not gap & _QUALIFIER_WORDS:
            groups.append([mention])
        elif len(groups[-1]) == 1 and mention.category != head.category:
            groups[-1].append(mention)  # "the table where the flowerpot is placed"
        # else a second description of the same thing ("the intersection at the centre of
        # the lab") or a landmark of a landmark: nothing new to find
    return groups


def _analyse(norm: str, original: str, start: int, end: int) -> list[_Clause]:
    """The clause between ``start`` and ``end``; a turn made at a landmark ("turn left at the
    bookshelf") comes back as a second, motion clause after it."""
    work = _Work(norm[start:end])
    clause = _Clause(start, end, "empty")
    preamble = work.take(_PREAMBLE)
    mentions = vocab.find_mentions(work.masked)
    for m in mentions:
        work.claim(m.start, m.end)
    hints, used = _route_hints(work, mentions)
    mentions = [m for i, m in enumerate(mentions) if i not in used]
    follow = work.take(_FOLLOW)
    between = work.take(_BETWEEN)
    if mentions:
        # relations first, so "at the back" is not read as "move back"
        relations: list[tuple[int, int, str]] = []
        for name, pattern in _RELATIONS:
            relations += [(m.start(), m.end(), name) for m in work.take(pattern)]
        motions = _find_motions(work, linear=False,
                                mention_starts=frozenset(m.start for m in mentions))
    else:
        relations = []
        motions = _find_motions(work, linear=True)
    after: list[_Clause] = []
    if mentions:
        # "turn left at the bookshelf": the turn is made on arrival, not on the way there
        at_landmark = [(s, e, a) for s, e, a in motions
                       if a.action in _TURNS and _AT_LANDMARK.match(work.text, e)]
        after = [_Clause(start + s, start + e, "motion", motions=[a], inline=True)
                 for s, e, a in at_landmark]
        motions = [m for m in motions if m not in at_landmark]
    turn_hints = [(pos, a.action.value) for pos, _, a in motions if a.action in _TURNS]
    clause.hints = [h for _, h in sorted(hints + (turn_hints if mentions else []))]

    if mentions:
        spans: list[tuple[int, int]] = []
        targets = _targets(work, mentions, relations, between, original, start, end, spans)
        clause.kind = "target"
        clause.targets = targets
        # "the printer near the window": a noun left over is refused, never dropped
        clause.unknown = _ungrounded_nouns(work, [(s - start, e - start) for s, e in spans])
        if between:
            clause.subgoal_kind = SubgoalKind.BETWEEN
        elif follow and targets[0].category == _PERSON:
            clause.subgoal_kind = SubgoalKind.FOLLOW
            clause.targets = targets[:1]
        else:
            clause.subgoal_kind = SubgoalKind.REACH
        return [clause, *after]
    if between:
        raise UsageError(f"'between' needs two objects, e.g. 'move between the box and the "
                         f"chair'; {original[start:end].strip()!r} names none I know")
    clause.motions = [a for _, _, a in motions]
    if follow:
        clause.kind = "follow_ref"
        pronoun = _PRONOUN.search(work.text)
        text = original[start + pronoun.start():start + pronoun.end()] if pronoun else ""
        clause.targets = [TargetSpec(_PERSON, text=text)]
    elif hints:
        clause.kind = "route"
        clause.hints = [h for _, h in sorted(hints + turn_hints)]
    elif motions:
        clause.kind = "motion"
    elif preamble:
        clause.kind = "preamble"
    else:
        clause.unknown = _unknown_words(work)
        clause.kind = "unknown" if clause.unknown else "empty"
    return [clause]


def _targets(work: _Work, mentions: list[vocab.Mention], relations: list[tuple[int, int, str]],
             between: list[re.Match[str]], original: str, start: int, end: int,
             spans: list[tuple[int, int]]) -> list[TargetSpec]:
    """The clause's targets, each with the relation that belongs to it; two for "between".
    The noun phrase of each (a span of the whole text) is appended to ``spans``."""
    groups = _group_mentions(work.text, mentions)
    if between:
        inside = [g for g in groups if g[0].start >= between[0].start()]
        groups = inside if len(inside) >= 2 else groups
        if len(groups) < 2:
            raise UsageError(
                f"'between' needs two objects, e.g. 'move between the box and the chair'; "
                f"{original[start:end].strip()!r} names {len(groups)}")
        groups = groups[:2]
    targets = []
    for i, group in enumerate(groups):
        next_start = groups[i + 1][0].start if i + 1 < len(groups) else len(work.text)
        # a relation belongs to the target it follows (or the first target)
        rel = next(((s, e, name) for s, e, name in relations
                    if group[0].start <= s < next_start or (i == 0 and s < group[0].start)),
                   None)
        spec, ts, te = _target(work, group, rel[2] if rel else None, start)
        if rel and rel[0] >= group[-1].end:  # "the cabinet on the left front side"
            te = max(te, rel[1] + start)
        targets.append(_with_text(spec, original[ts:te]))
        spans.append((ts, te))
    return targets


def _with_text(spec: TargetSpec, text: str) -> TargetSpec:
    return TargetSpec(spec.category, spec.colour, spec.name, spec.relation, spec.near,
                      text.strip(" ,.;:!?"))


# -------------------------------------------------------------------------- splitting
def _pieces(pattern: re.Pattern[str], text: str, start: int, end: int) -> list[tuple[int, int]]:
    spans, at = [], start
    for m in pattern.finditer(text, start, end):
        spans.append((at, m.start()))
        at = m.end()
    spans.append((at, end))
    return spans


def _trim(text: str, start: int, end: int) -> tuple[int, int]:
    """Drop leading connectives ("and", "first", "next") and trailing ones and punctuation."""
    while True:
        lead = _LEAD.match(text, start, end)
        if lead and lead.end() > start:
            start = lead.end()
            continue
        trail = _TRAIL.search(text, start, end)
        if trail and trail.start() < end:
            end = trail.start()
            continue
        return start, end


def _starts_with_verb(text: str, start: int, end: int) -> bool:
    first = _WORD.match(text, start, end)
    return bool(first and first.group() in _VERBS)


def _split(norm: str) -> list[tuple[int, int]]:
    """Clause spans, in order (see module doc for the splitting rules)."""
    clauses: list[tuple[int, int]] = []
    for s, e in _pieces(_SENTENCE, norm, 0, len(norm)):
        for s2, e2 in _pieces(_CONNECTIVE, norm, s, e):
            merged: list[tuple[int, int]] = []
            for ps, pe in _pieces(_COMMA, norm, s2, e2):
                ps, pe = _trim(norm, ps, pe)
                if ps >= pe:
                    continue
                # a comma starts a new clause only when a verb follows ("..., pass by a room")
                if merged and not _starts_with_verb(norm, ps, pe):
                    merged[-1] = (merged[-1][0], pe)
                else:
                    merged.append((ps, pe))
            for ms, me in merged:
                for cs, ce in _pieces(_AND_VERB, norm, ms, me):
                    cs, ce = _trim(norm, cs, ce)
                    if cs < ce:
                        clauses.append((cs, ce))
    return clauses


# --------------------------------------------------------------------------- building
@dataclass
class _Draft:
    kind: SubgoalKind
    start: int
    end: int
    clause: int  # index of the last clause it took
    targets: list[TargetSpec] = field(default_factory=list)
    motions: list[MotionCommand] = field(default_factory=list)
    hints: list[str] = field(default_factory=list)


def _leads_to_target(clauses: list[_Clause], index: int) -> bool:
    """Whether the next clause that is not a route phrase names a target."""
    for clause in clauses[index + 1:]:
        if clause.kind in ("route", "empty"):
            continue
        return clause.kind in ("target", "follow_ref")
    return False


def _dedupe(hints: list[str]) -> list[str]:
    """Repeated route hints say nothing new; repeated turns do (two lefts)."""
    out: list[str] = []
    for hint in hints:
        if hint in out and not hint.startswith("turn_"):
            continue
        out.append(hint)
    return out


def _build(clauses: list[_Clause]) -> list[_Draft]:
    return _Builder(clauses).build()


class _Builder:
    """Turns analysed clauses into subgoal drafts, one clause kind per method."""

    def __init__(self, clauses: list[_Clause]) -> None:
        self.clauses = clauses
        self.drafts: list[_Draft] = []
        self.pending: list[_Clause] = []  # route phrases waiting for the target they lead to
        self.literal = False  # after "follow these steps:" motions are carried out as said

    def build(self) -> list[_Draft]:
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
        self._finish()
        for draft in self.drafts:
            draft.hints = _dedupe(draft.hints)
        return self.drafts

    def _take_pending(self, draft: _Draft) -> None:
        if self.pending:
            draft.hints = [h for p in self.pending for h in p.hints] + draft.hints
            outer = [p.start for p in self.pending if not p.inline]
            draft.start = min([draft.start, *outer])
            self.pending.clear()

    def _follows_person(self, index: int) -> _Draft | None:
        prev = self.drafts[-1] if self.drafts else None
        if (prev and prev.kind is SubgoalKind.REACH and prev.clause == index - 1
                and len(prev.targets) == 1 and prev.targets[0].category == _PERSON):
            return prev
        return None

    def _motion(self, i: int, clause: _Clause) -> None:
        single_turn = len(clause.motions) == 1 and clause.motions[0].action in _TURNS
        if not self.literal and single_turn and _leads_to_target(self.clauses, i):
            # "turn right and enter the main door": the turn says where to look
            clause.hints = [clause.motions[0].action.value]
            self.pending.append(clause)
            return
        last = self.drafts[-1] if self.drafts else None
        if (clause.motions == [MotionCommand(MacroAction.STOP)] and not self.pending and last
                and last.kind in (SubgoalKind.REACH, SubgoalKind.BETWEEN)):
            last.end = clause.end  # reaching a target already ends in a stop
            return
        if last and last.kind is SubgoalKind.MOTIONS and not self.pending:
            last.motions += clause.motions
            last.end, last.clause = clause.end, i
        else:
            self.drafts.append(_Draft(SubgoalKind.MOTIONS, clause.start, clause.end, i,
                                      motions=list(clause.motions)))

    def _follow_ref(self, i: int, clause: _Clause) -> None:
        prev = self._follows_person(i)
        if prev:  # "find a person and follow them"
            prev.kind = SubgoalKind.FOLLOW
            prev.end, prev.clause = clause.end, i
            prev.hints += clause.hints
            self._take_pending(prev)
            return
        draft = _Draft(SubgoalKind.FOLLOW, clause.start, clause.end, i,
                       targets=list(clause.targets), hints=list(clause.hints))
        self._take_pending(draft)
        self.drafts.append(draft)

    def _target(self, i: int, clause: _Clause) -> None:
        kind = clause.subgoal_kind or SubgoalKind.REACH
        prev = self._follows_person(i) if kind is SubgoalKind.FOLLOW else None
        if prev:  # "find the man in red, then follow the man"
            prev.targets = [_merge_person(prev.targets[0], clause.targets[0])]
            prev.kind = SubgoalKind.FOLLOW
            prev.end, prev.clause = clause.end, i
            prev.hints += clause.hints
            return
        if kind is not SubgoalKind.REACH:
            draft = _Draft(kind, clause.start, clause.end, i, targets=list(clause.targets),
                           hints=list(clause.hints))
            self._take_pending(draft)
            self.drafts.append(draft)
            return
        for n, target in enumerate(clause.targets):  # "go to the chair and the table": two
            draft = _Draft(kind, clause.start, clause.end, i, targets=[target],
                           hints=list(clause.hints) if n == 0 else [])
            if n == 0:
                self._take_pending(draft)
            self.drafts.append(draft)

    def _finish(self) -> None:
        if not self.pending:
            return
        pending = self.pending
        targets = [d for d in self.drafts if d.kind is not SubgoalKind.MOTIONS]
        if targets:
            # route words after the last target still describe the way to it
            last = targets[-1]
            last.hints += [h for p in pending for h in p.hints]
            if last is self.drafts[-1]:
                last.end = max(last.end, pending[-1].end)
            return
        # nothing to reach: the route phrases' own motions are all there is to do
        motions = [m for p in pending for m in p.motions]
        if motions:
            self.drafts.append(_Draft(SubgoalKind.MOTIONS, pending[0].start, pending[-1].end,
                                      len(self.clauses), motions=motions))


def _merge_person(old: TargetSpec, new: TargetSpec) -> TargetSpec:
    return TargetSpec(_PERSON, new.colour or old.colour, new.name or old.name,
                      new.relation or old.relation, new.near or old.near, old.text or new.text)


# ------------------------------------------------------------------------------ API
_EXAMPLES = ("'find a blue trash can', 'walk to the cabinet on the left front side', "
             "'move in between the box and the chair', 'find a person and follow them', "
             "'move forward, turn left, and stop'")


def _help() -> str:
    objects = ", ".join(vocab.describe_category(c) for c in vocab.CATEGORY_NAMES)
    return (f"I understand objects ({objects}), colours, 'between' two objects, following a "
            f"person, and motions (move forward/backward, turn left/right/around, stop); "
            f"for example {_EXAMPLES}")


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
        raise UsageError(f"the instruction is empty; {_help()}")
    norm = _normalise(text)
    clauses = [c for s, e in _split(norm) for c in _analyse(norm, text, s, e)]
    unknown = [w for c in clauses for w in c.unknown]
    if unknown:
        words = ", ".join(f"'{w}'" for w in dict.fromkeys(unknown))
        raise UsageError(f"cannot ground {words} in the instruction {text.strip()!r}; {_help()}")
    drafts = _build(clauses)
    if not drafts:
        raise UsageError(f"the instruction {text.strip()!r} names no object, person or motion "
                         f"I can act on; {_help()}")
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
