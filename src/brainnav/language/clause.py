"""One clause of an instruction analysed: what it names, how it moves, and what it leaves over.

The order of the rules matters, since each claims the words it reads: object names first,
then ways to keep going ("follow the wall", "until you reach"), ends ("at the far end"), noun
phrases the lexicon does not know (grounded or refused), route phrases (corridors, passing,
avoiding), following, "between", relations ("on the left"), and motions last.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

from brainnav import ontology as vocab
from brainnav.errors import UsageError
from brainnav.grounding import Grounder
from brainnav.language.motions import TURNS, find_motions
from brainnav.language.nouns import (
    describing_words,
    ground_spans,
    phrase_spans,
    ungrounded_nouns,
    unknown_words,
)
from brainnav.language.patterns import (
    AT_LANDMARK,
    BETWEEN,
    ENTER_ROOM,
    EXTREME,
    FIND_IT,
    FOLLOW,
    NARRATIVE,
    PLACE_PHRASES,
    PREAMBLE,
    PRONOUN,
    RELATIONS,
    ROOM_COMPOUND,
    ROOM_WORD,
)
from brainnav.language.reading import Clause, Work
from brainnav.language.route import (
    Along,
    PassHit,
    add_way_hint,
    find_along,
    route_hints,
    take_distance,
    take_way_end,
)
from brainnav.language.targets import Qualifier, clause_targets
from brainnav.types import MotionCommand, SubgoalKind, TargetSpec

PERSON = "person"


@dataclass
class _Read:
    """What the rules found in one clause, before it is classified."""

    work: Work
    mentions: list[vocab.Mention]
    along: Along
    qualifiers: list[Qualifier]
    hints: list[tuple[int, str]]
    passing: PassHit | None  # "pass the sofa" as the clause's own subgoal
    follow: list[re.Match[str]]
    between: list[re.Match[str]]
    motions: list[tuple[int, int, MotionCommand]]
    preamble: bool
    distance_m: float | None
    rooms: list[tuple[int, str]]  # (where, "room:kitchen")
    entered: list[tuple[int, str]]  # rooms gone into ("into the lab"): (where, "room:lab")


def _room(m: re.Match[str]) -> str:
    """A room the instruction places things in: a hint ("room:kitchen"), since the robot
    sees objects, not rooms."""
    return "room:" + " ".join(m.group("room").split())


#: Words before a room that make it where to go ("go to the kitchen"), not where things are
_TO_ROOM = frozenset(["to", "towards", "toward", "reach", "reached", "find", "visit", "until",
                      "till"])


#: Words before a room that put the robot in it ("go to the kitchen", "in the kitchen, ...",
#: "into the kitchen"), so that a target named after it is in that room; "past", "through",
#: "out of", "from" do not
_IN_ROOM = (_TO_ROOM - {"until", "till"}) | {"into", "in", "inside", "within", "enter",
                                             "enters", "entering", "at"}
#: The one-word rooms "enter the lab" names (ENTER_ROOM); "enter the room" names no type
_TYPED = frozenset(["lab", "laboratory", "office", "classroom"])


def _room_goal(read: _Read) -> str | None:
    for at, hint in read.rooms:
        before = read.work.text[:at].split()
        if before and (before[-1] in _TO_ROOM or (read.along.until is not None
                                                  and at >= read.along.until.start())):
            return hint.removeprefix("room:")
    return None


#: Route hints that take the robot out of a room it went into: "go into the lab, then down the
#: hallway to the bin" names no bin in the lab
LEAVING = frozenset(["corridor", "exit_room"])


def _leaves_room(read: _Read, room: str) -> bool:
    """Whether a way out of the room is said after it in the clause."""
    at = max(a for a, h in [*read.rooms, *read.entered] if h == room)
    return any(a > at and h in LEAVING for a, h in read.hints)


def _rooms_in(read: _Read, before: int) -> list[str]:
    """Rooms said before ``before`` that the words put the robot in ("go to the kitchen",
    "in the kitchen", "go into the lab"), in order, as "room:<type>"; not one it leaves
    after."""
    def put_in(at: int) -> bool:
        words = read.work.text[:at].split()
        return bool(words) and words[-1] in _IN_ROOM
    said = [(at, hint) for at, hint in read.rooms if at < before and put_in(at)]
    return [hint for _, hint in sorted(said + [e for e in read.entered if e[0] < before])
            if not _leaves_room(read, hint)]


def _own_room(read: _Read, head: int) -> list[str]:
    """ "The lab sink", "the meeting room table": a room right before the noun names the
    thing's own room, whatever the verb."""
    return [hint for at, hint in read.rooms
            if any(p.fullmatch(read.work.text[at:head].rstrip()) for p in (ROOM_WORD,
                                                                             ROOM_COMPOUND))]


def _extreme_of(m: re.Match[str]) -> str:
    return "near" if m.group("near") or m.group("which") == "near" else "far"


def _sort_out_passes(read_mentions: list[vocab.Mention], passes: list[PassHit],
                     used: set[int], along: Along,
                     hints: list[tuple[int, str]]) -> PassHit | None:
    """Decide what "pass the X" is: the clause's subgoal when nothing else is named and no
    "until" ends it ("walk 3 metres past the door"); else a hint on the way to the target
    ("go past the sofa to the window"). Mentions before an "until" become hints too."""
    passed = {p.mention for p in passes}
    others = [i for i in range(len(read_mentions)) if i not in used and i not in passed]
    if passes and not others and along.until is None:
        return passes[0]
    for hit in passes:
        used.add(hit.mention)
        hints.append((hit.start, f"pass_{read_mentions[hit.mention].category}"))
    if along.until is not None:
        for i in others:
            if read_mentions[i].end <= along.until.start():
                used.add(i)
                hints.append((read_mentions[i].start, f"along_{read_mentions[i].category}"))
    return None


def _places(work: Work, mentions: list[vocab.Mention]) -> list[Qualifier]:
    """Walls, corners and "the room" said after a thing ("the bin in the corner"): where it
    stands, not targets (read before the words are refused as rooms)."""
    first = min(m.end for m in mentions)
    found = []
    for name, pattern in PLACE_PHRASES:
        for m in pattern.finditer(work.masked):
            if m.start() >= first:
                work.claim(m.start(), m.end())
                found.append(Qualifier(m.start(), m.end(), "place", name))
    return found


def _rooms_of_things(work: Work, mentions: list[vocab.Mention],
                     rooms: list[re.Match[str]]) -> list[Qualifier]:
    """ "The plant in the kitchen": a room said after a thing is where it stands (a place
    the matcher checks where perception tells rooms), unless it is where to go."""
    first = min(m.end for m in mentions)
    found = []
    for m in rooms:
        before = work.text[:m.start()].split()
        if m.start() >= first and not (before and before[-1] in _TO_ROOM):
            found.append(Qualifier(m.start(), m.end(), "place", _room(m)))
    return found


def _read(norm: str, start: int, end: int, grounded: list[vocab.Mention],
          refused: list[tuple[int, int]], describing: dict[int, str]) -> _Read:
    """Every rule over the clause in order; ``grounded`` are mentions of noun phrases the
    lexicon did not know, ``refused`` the spans of those nothing grounds (set aside), and
    ``describing`` words that are part of a known noun's description."""
    work = Work(norm[start:end])
    work.describing = describing
    for s, e in refused:
        work.claim(s, e)
    for at, word in describing.items():
        work.claim(at, at + len(word))
    preamble = bool(work.take(PREAMBLE))
    room_said = work.take(ROOM_COMPOUND)
    rooms = [(m.start(), _room(m)) for m in room_said]
    mentions = vocab.find_mentions(work.masked)
    for m in [*mentions, *grounded]:
        work.claim(m.start, m.end)
    mentions = sorted(mentions + grounded, key=lambda m: m.start)
    along = find_along(work)
    ends = work.take(EXTREME)
    qualifiers = [Qualifier(m.start(), m.end(), "extreme", _extreme_of(m)) for m in ends]
    if not mentions:
        take_way_end(work, along)
        for way in ends:  # "walk to the far end of the corridor": as far as the way goes
            along.way_end = True
            add_way_hint(along.hints, way.start(), way.group("of"))
        qualifiers = []
    entered = [(m.start(), f"room:{m.group('room')}") for m in ENTER_ROOM.finditer(work.masked)
               if m.group("room") in _TYPED]
    hints, passes, used = route_hints(work, mentions)
    room_words = work.take(ROOM_WORD)
    room_said += room_words
    rooms += [(m.start(), _room(m)) for m in room_words]
    hints += along.hints + rooms
    passing = _sort_out_passes(mentions, passes, used, along, hints)
    mentions = [m for i, m in enumerate(mentions) if i not in used]
    if mentions:  # before "between", which "in the middle of the room" would read as
        qualifiers += _places(work, mentions) + _rooms_of_things(work, mentions, room_said)
    follow = work.take(FOLLOW)
    between = work.take(BETWEEN)
    if mentions:
        # relations first, so "at the back" is not read as "move back"
        for name, pattern in RELATIONS:
            qualifiers += [Qualifier(m.start(), m.end(), "relation", name)
                           for m in work.take(pattern)]
        qualifiers.sort(key=lambda q: q.start)
        motions = find_motions(work, linear=False,
                               mention_starts=frozenset(m.start for m in mentions))
    else:
        # "move forward until you reach the wall" moves along, not one step
        literal = along.until is None and not along.way_end and not along.explicit
        motions = find_motions(work, linear=literal)
    distance = take_distance(work)
    if passing is not None and passing.metres is not None:
        distance = passing.metres
    return _Read(work, mentions, along, qualifiers, hints, passing, follow, between, motions,
                 preamble, distance, rooms, entered)


def analyse(norm: str, original: str, start: int, end: int,
            grounder: Grounder | None = None) -> list[Clause]:
    """The clause between ``start`` and ``end``; a turn made at a landmark ("turn left at the
    bookshelf") comes back as a second, motion clause after it."""
    clause = Clause(start, end, "empty")
    read = _read(norm, start, end, [], [], {})
    spans, describing = phrase_spans(read.work)
    if spans or describing:
        # words no rule accounts for, where a noun stands: grounded, then read again with them
        text = read.work.text
        grounded, refused = ground_spans(text, spans, grounder)
        clause.nouns += [text[s:e] for s, e in refused]
        words = describing_words(text, describing, read.mentions, grounder)
        read = _read(norm, start, end, grounded, refused, words)
    clause.distance_m = read.distance_m
    motions = read.motions
    after: list[Clause] = []
    if read.mentions:
        # "turn left at the bookshelf": the turn is made on arrival, not on the way there
        at_landmark = [(s, e, a) for s, e, a in motions
                       if a.action in TURNS and AT_LANDMARK.match(read.work.text, e)]
        after = [Clause(start + s, start + e, "motion", motions=[a], inline=True)
                 for s, e, a in at_landmark]
        motions = [m for m in motions if m not in at_landmark]
    turn_hints = [(pos, a.action.value) for pos, _, a in motions if a.action in TURNS]
    if read.mentions:
        clause.hints = [h for _, h in sorted(read.hints + turn_hints)]
        _target_clause(clause, read, original)
        if NARRATIVE.match(read.work.text):  # "someone left a blue bike in the lab, ..."
            clause.kind = "context"
            clause.targets = [t for t in clause.targets if t.category != PERSON][-1:]
        return [clause, *after]
    if read.between:
        raise UsageError(f"'between' needs two objects, e.g. 'move between the box and the "
                         f"chair'; {original[start:end].strip()!r} names none I know")
    clause.motions = [a for _, _, a in motions]
    _other_clause(clause, read, original, turn_hints)
    return [clause]


def _target_clause(clause: Clause, read: _Read, original: str) -> None:
    spans: list[tuple[int, int]] = []
    targets = clause_targets(read.work, read.mentions, read.qualifiers, read.between, original,
                             clause.start, clause.end, spans)
    clause.kind = "target"
    # "in the kitchen find the plant", "go into the lab to the bin": the room said before the
    # first target is where it stands, unless its own words place it ("... in the hallway")
    first = min(m.start for m in read.mentions)
    room = _rooms_in(read, first)[-1:] or _own_room(read, first)
    if room and targets and not targets[0].place:
        targets[0] = dataclasses.replace(targets[0], place=room[0])
    clause.targets = targets
    # "the kitchen near the window": a noun left over is refused, never dropped
    clause.nouns += ungrounded_nouns(read.work, [(s - clause.start, e - clause.start)
                                                 for s, e in spans])
    if read.between and len(targets) == 2:
        clause.subgoal_kind = SubgoalKind.BETWEEN
    elif read.along.until is not None:
        clause.subgoal_kind = SubgoalKind.ALONG
        clause.targets = targets[:1]
        if read.along.seen:
            clause.hints.append("until_seen")
    elif read.passing is not None:
        clause.subgoal_kind = SubgoalKind.PASS
        if read.passing.steps:
            clause.hints.append(f"beyond_steps_{read.passing.steps}")
    elif read.follow and targets[0].category == PERSON:
        clause.subgoal_kind = SubgoalKind.FOLLOW
        clause.targets = targets[:1]
    else:
        clause.subgoal_kind = SubgoalKind.REACH


def _other_clause(clause: Clause, read: _Read, original: str,
                  turn_hints: list[tuple[int, str]]) -> None:
    """A clause that names no object: a way to keep going, a follow, a route, motions."""
    along = read.along
    hints = [h for _, h in sorted(read.hints + turn_hints)]
    # "keep going until you reach the kitchen": a noun left over is refused here too
    clause.nouns += ungrounded_nouns(read.work, [])
    goal = _room_goal(read)
    clause.room_goal = goal  # refused unless a target follows ("go to the kitchen and ...")
    entered = _rooms_in(read, len(read.work.text))
    clause.room_in = entered[-1] if entered else None
    if goal and along.until is not None:
        clause.nouns.append(goal)  # a room to reach is not an object the robot can see
    if along.until is not None or along.way_end:
        clause.kind = "along"  # "follow the wall until you reach the end of the hallway"
        clause.hints = hints
    elif FIND_IT.search(read.work.text) and not read.follow:
        clause.kind = "find_ref"  # "go find it": what an earlier clause told of
        clause.hints = hints
    elif read.follow:
        clause.kind = "follow_ref"
        pronoun = PRONOUN.search(read.work.text)
        text = (original[clause.start + pronoun.start():clause.start + pronoun.end()]
                if pronoun else "")
        clause.targets = [TargetSpec(PERSON, text=text)]
    elif read.hints:
        clause.kind = "route"
        clause.hints = hints
        clause.along = ("explicit" if along.explicit else
                        "corridor" if "corridor" in hints else "")
    elif clause.motions:
        clause.kind = "motion"
    elif read.preamble:
        clause.kind = "preamble"
    else:
        clause.unknown = unknown_words(read.work)
        clause.kind = "unknown" if clause.unknown else "empty"
