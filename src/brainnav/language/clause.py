"""One clause of an instruction analysed: its motions, route hints, targets, unknown words."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from brainnav import ontology as vocab
from brainnav.errors import UsageError
from brainnav.language.patterns import (
    AT_LANDMARK,
    AVOID,
    BETWEEN,
    CORRIDOR,
    ENTER_ROOM,
    EXIT_ROOM,
    FOLLOW,
    FORWARD_ALONE,
    LINEAR,
    MOTION_PATTERNS,
    NEAR_TAIL,
    OBSTACLE,
    PASS,
    POST_COLOUR,
    PREAMBLE,
    PRONOUN,
    QUALIFIER_WORDS,
    RELATIONS,
    ROOM,
    SEPARATOR_WORDS,
    STOP,
)
from brainnav.language.words import (
    COLOUR_ALT,
    DETERMINERS,
    FILLER,
    LEFT_RIGHT,
    MAX_COUNT,
    MAX_DISTANCE_M,
    MODIFIERS,
    NUMBERS,
    WORD,
    wordset,
)
from brainnav.types import MacroAction, MotionCommand, SubgoalKind, TargetSpec

TURNS = frozenset({MacroAction.TURN_LEFT, MacroAction.TURN_RIGHT, MacroAction.TURN_AROUND})
PERSON = "person"


# --------------------------------------------------------------------------- clauses
@dataclass
class Clause:
    start: int  # span in the normalised text
    end: int
    kind: str  # "preamble", "target", "follow_ref", "motion", "route", "empty", "unknown"
    subgoal_kind: SubgoalKind | None = None
    targets: list[TargetSpec] = field(default_factory=list)
    motions: list[MotionCommand] = field(default_factory=list)
    hints: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)
    inline: bool = False  # cut out of a target clause ("turn left at the bookshelf")


class Work:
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


def spoken_number(number: str) -> float | None:
    key = re.sub(r"\s+", " ", number)
    value = NUMBERS.get(key)
    if value is not None:
        return value
    try:
        return float(key)
    except ValueError:
        return None


def amount(number: str | None, unit: str | None) -> tuple[int, float | None]:
    """(repetitions, metres) from "two steps", "3 metres", "twice": a distance is kept in
    metres (the robot's step length turns it into steps); 1 repetition when nothing is said."""
    value = spoken_number(number) if number else None
    if value is None:
        return 1, None
    if unit is not None and (unit.startswith(("metre", "meter")) or unit == "m") and value > 0:
        return 1, min(value, MAX_DISTANCE_M)
    return max(1, min(round(value), MAX_COUNT)), None


def repeat_count(text: str | None) -> int:
    if not text:
        return 1
    text = re.sub(r"\s+times$", "", text.strip())
    return amount(text, None)[0]


def find_motions(work: Work, linear: bool,
                  mention_starts: frozenset[int] = frozenset()) -> list[tuple[int, int,
                                                                              MotionCommand]]:
    """Motion commands (start, end, command) in the clause; straight moves and stops only when
    ``linear`` (in a target clause "go back to the chair" moves nowhere literally)."""
    found: list[tuple[int, int, MotionCommand]] = []
    for action, pattern in MOTION_PATTERNS:
        for m in pattern.finditer(work.masked):
            at = len(work.masked) - len(work.masked[m.end():].lstrip(" "))
            if action is not MacroAction.TURN_AROUND and at in mention_starts:
                continue  # "head to the left cabinet": "left" describes the cabinet
            work.claim(m.start(), m.end())
            times = repeat_count(m.groupdict().get("times"))
            found.extend((m.start(), m.end(), MotionCommand(action)) for _ in range(times))
    if linear:
        for m in work.take(LINEAR):
            d = m.group("dir")
            action = (MacroAction.BACKWARD if d.startswith(("back", "reverse", "in"))
                      else MacroAction.FORWARD)
            n, metres = (amount(m.group("pre"), m.group("preu")) if m.group("pre")
                         else amount(m.group("post"), m.group("postu")) if m.group("post")
                         else (repeat_count(m.group("times")), None))
            found.extend((m.start(), m.end(), MotionCommand(action, metres)) for _ in range(n))
        found.extend((m.start(), m.end(), MotionCommand(MacroAction.FORWARD))
                     for m in work.take(FORWARD_ALONE))
        found.extend((m.start(), m.end(), MotionCommand(MacroAction.STOP))
                     for m in work.take(STOP))
    found.sort(key=lambda item: item[0])
    return found


def route_hints(work: Work, mentions: list[vocab.Mention]) -> tuple[list[tuple[int, str]],
                                                                      set[int]]:
    """Route hints (corridor, rooms, passing, avoiding) and the mentions they use up."""
    hints: list[tuple[int, str]] = []
    used: set[int] = set()
    hints += [(m.start(), "corridor") for m in work.take(CORRIDOR)]
    hints += [(m.start(), "enter_room") for m in work.take(ENTER_ROOM)]
    hints += [(m.start(), "exit_room") for m in work.take(EXIT_ROOM)]
    starts = {m.start: i for i, m in enumerate(mentions)}
    for lead, kind in ((PASS, "pass"), (AVOID, "avoid")):
        for m in list(lead.finditer(work.masked)):
            pos = m.end()
            # skip colour words: "pass the red sofa"
            colour = re.match(rf"(?:(?:{COLOUR_ALT})\s+)*", work.masked[pos:])
            at = pos + (colour.end() if colour else 0)
            if at in starts:
                index = starts[at]
                used.add(index)
                mention = mentions[index]
                work.claim(m.start(), mention.end)
                hints.append((m.start(), "avoid_obstacle" if kind == "avoid"
                              else f"pass_{mention.category}"))
                continue
            follow = (ROOM if kind == "pass" else OBSTACLE).match(work.masked, pos)
            if follow:
                work.claim(m.start(), follow.end())
                hints.append((m.start(), "pass_room" if kind == "pass" else "avoid_obstacle"))
    return hints, used


def unknown_words(work: Work) -> list[str]:
    words = []
    for m in WORD.finditer(work.masked):
        word = m.group()
        base = word[:-2] if word.endswith("'s") else word
        if base in FILLER or word in FILLER or base.replace(".", "").isdigit():
            continue
        words.append(word)
    return words


#: Words after which a word stands where a noun does: "the printer", "to printers".
NOUN_LEADS = DETERMINERS | wordset("""to toward towards into onto in on at of for by near
    from with beside behind past through across along under above below between around over""")


def ungrounded_nouns(work: Work, spans: list[tuple[int, int]]) -> list[str]:
    """Words of a target clause that stand where a noun does ("go to the printer near the
    window": 'printer') and that no object, colour or route word accounts for. Words inside a
    target's own noun phrase, and unknown verbs ("grab the chair"), are not counted."""
    words = list(WORD.finditer(work.text))
    free = {m.start() for m in WORD.finditer(work.masked)}  # not claimed by any rule
    unknown: list[str] = []
    for i, m in enumerate(words):
        word = m.group()
        base = word[:-2] if word.endswith("'s") else word
        if (m.start() not in free or any(s <= m.start() < e for s, e in spans)
                or base in FILLER or word in FILLER or base in MODIFIERS
                or base.replace(".", "").isdigit()):
            continue
        # walk back over adjectives and other unknown words to what leads the phrase
        lead = next((w.group() for w in reversed(words[:i])
                     if w.group() not in MODIFIERS and not (w.start() in free and w.group()
                                                             not in FILLER)), None)
        if lead in NOUN_LEADS:
            unknown.append(word)
    return unknown


def noun_phrase(work: Work, group: list[vocab.Mention], relation: str | None,
            offset: int) -> tuple[TargetSpec, int, int]:
    """TargetSpec for a head mention and its landmark; also the noun phrase's span."""
    head = group[0]
    text = work.text
    # walk back over adjectives and one determiner: "the big blue bin", "the lab's main door"
    start = head.start
    modifiers: list[str] = []
    for m in reversed(list(WORD.finditer(text, 0, head.start))):
        word = m.group()
        if word in MODIFIERS or word.endswith("'s"):
            modifiers.insert(0, word)
            start = m.start()
            continue
        if word in DETERMINERS:
            start = m.start()
        break
    colour = vocab.colour_of(" ".join(w for w in modifiers if not w.endswith("'s")))
    end = head.end
    if colour is None:
        for pattern in POST_COLOUR:
            post = pattern.match(text, head.end)
            if post:
                colour = vocab.colour_of(post.group("c"))
                end = post.end()
                break
    if relation is None:
        sides = [LEFT_RIGHT[w] for w in modifiers if w in LEFT_RIGHT]
        relation = sides[-1] if sides else None
    near = None
    if len(group) > 1:
        near = group[1].category
        tail = NEAR_TAIL.match(text, group[1].end)
        end = max(end, tail.end() if tail else group[1].end)
    spec = TargetSpec(category=head.category, colour=colour, name=head.name, relation=relation,
                      near=near, text="")
    return spec, start + offset, end + offset


def group_mentions(text: str, mentions: list[vocab.Mention]) -> list[list[vocab.Mention]]:
    """Split mentions into targets, each a head and at most one landmark it is described by."""
    groups: list[list[vocab.Mention]] = []
    for mention in mentions:
        if not groups:
            groups.append([mention])
            continue
        gap = set(WORD.findall(text[groups[-1][-1].end:mention.start]))
        head = groups[-1][0]
        if gap & SEPARATOR_WORDS or not gap & QUALIFIER_WORDS:
            groups.append([mention])
        elif len(groups[-1]) == 1 and mention.category != head.category:
            groups[-1].append(mention)  # "the table where the flowerpot is placed"
        # else a second description of the same thing ("the intersection at the centre of
        # the lab") or a landmark of a landmark: nothing new to find
    return groups


def analyse(norm: str, original: str, start: int, end: int) -> list[Clause]:
    """The clause between ``start`` and ``end``; a turn made at a landmark ("turn left at the
    bookshelf") comes back as a second, motion clause after it."""
    work = Work(norm[start:end])
    clause = Clause(start, end, "empty")
    preamble = work.take(PREAMBLE)
    mentions = vocab.find_mentions(work.masked)
    for m in mentions:
        work.claim(m.start, m.end)
    hints, used = route_hints(work, mentions)
    mentions = [m for i, m in enumerate(mentions) if i not in used]
    follow = work.take(FOLLOW)
    between = work.take(BETWEEN)
    if mentions:
        # relations first, so "at the back" is not read as "move back"
        relations: list[tuple[int, int, str]] = []
        for name, pattern in RELATIONS:
            relations += [(m.start(), m.end(), name) for m in work.take(pattern)]
        motions = find_motions(work, linear=False,
                                mention_starts=frozenset(m.start for m in mentions))
    else:
        relations = []
        motions = find_motions(work, linear=True)
    after: list[Clause] = []
    if mentions:
        # "turn left at the bookshelf": the turn is made on arrival, not on the way there
        at_landmark = [(s, e, a) for s, e, a in motions
                       if a.action in TURNS and AT_LANDMARK.match(work.text, e)]
        after = [Clause(start + s, start + e, "motion", motions=[a], inline=True)
                 for s, e, a in at_landmark]
        motions = [m for m in motions if m not in at_landmark]
    turn_hints = [(pos, a.action.value) for pos, _, a in motions if a.action in TURNS]
    clause.hints = [h for _, h in sorted(hints + (turn_hints if mentions else []))]

    if mentions:
        spans: list[tuple[int, int]] = []
        targets = clause_targets(work, mentions, relations, between, original, start, end, spans)
        clause.kind = "target"
        clause.targets = targets
        # "the printer near the window": a noun left over is refused, never dropped
        clause.unknown = ungrounded_nouns(work, [(s - start, e - start) for s, e in spans])
        if between:
            clause.subgoal_kind = SubgoalKind.BETWEEN
        elif follow and targets[0].category == PERSON:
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
        pronoun = PRONOUN.search(work.text)
        text = original[start + pronoun.start():start + pronoun.end()] if pronoun else ""
        clause.targets = [TargetSpec(PERSON, text=text)]
    elif hints:
        clause.kind = "route"
        clause.hints = [h for _, h in sorted(hints + turn_hints)]
    elif motions:
        clause.kind = "motion"
    elif preamble:
        clause.kind = "preamble"
    else:
        clause.unknown = unknown_words(work)
        clause.kind = "unknown" if clause.unknown else "empty"
    return [clause]


def clause_targets(work: Work, mentions: list[vocab.Mention], relations: list[tuple[int, int, str]],
             between: list[re.Match[str]], original: str, start: int, end: int,
             spans: list[tuple[int, int]]) -> list[TargetSpec]:
    """The clause's targets, each with the relation that belongs to it; two for "between".
    The noun phrase of each (a span of the whole text) is appended to ``spans``."""
    groups = group_mentions(work.text, mentions)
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
        spec, ts, te = noun_phrase(work, group, rel[2] if rel else None, start)
        if rel and rel[0] >= group[-1].end:  # "the cabinet on the left front side"
            te = max(te, rel[1] + start)
        targets.append(with_text(spec, original[ts:te]))
        spans.append((ts, te))
    return targets


def with_text(spec: TargetSpec, text: str) -> TargetSpec:
    return TargetSpec(spec.category, spec.colour, spec.name, spec.relation, spec.near,
                      text.strip(" ,.;:!?"))
