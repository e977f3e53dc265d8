"""Where the target is likely to be: what the map has seen near each frontier, by meaning.

A frontier next to things that go with the target (a chair near a desk, a door near other
doors, a sink near the kitchen the words name) is worth more than one of the same gain next to
nothing of the kind: the embedder the project ships (:mod:`brainnav.grounding`) scores how
close in meaning the target's words, and the room the instruction names, are to the labels of
the objects seen within NEAR_RADIUS of the frontier (ESC, L3MVN and VLFM score frontiers with a
language model the same way). The prior knows only what this episode's views showed and what
the embedder learnt from text; it reads nothing of how scenes are furnished.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence

from brainnav.decision.rule_match import same_room
from brainnav.grounding import Grounder
from brainnav.memory import RememberedObject
from brainnav.ontology import KINDS
from brainnav.types import Subgoal, TargetSpec

#: Objects this close to a frontier (metres) tell what lies beyond it.
NEAR_RADIUS = 2.5
#: Similarity below this says nothing: kinds' names embed at a median 0.3 with MiniLM, the
#: closest of each kind at 0.4-0.8 (chair: chair row, sofa; kitchen: oven, sink, fridge).
SIMILARITY_FLOOR = 0.4
#: A frontier beside something as close in meaning as the target itself scores this much more
#: (with the prior on: the rule brain's ``semantic_weight`` turns it on, off by default).
WEIGHT = 1.0
#: The next subgoal's targets count for this share (looked for on the way to the current one).
NEXT_SHARE = 0.5

#: A frontier's position (metres, odometry frame) -> its multiplier (1.0: nothing known).
Prior = Callable[[tuple[float, float]], float]


def target_words(target: TargetSpec) -> str:
    """The words a target is looked for by: its kind ("trash can"), or its text. Colours are
    left out: a blue bin stands where bins stand, not where blue things do ("blue trash can"
    embeds at 0.5 with "blue bed", "trash can" with "bed" at 0.3)."""
    return target.category.replace("_", " ") if target.category else target.text


def object_words(obj: RememberedObject) -> str:
    """What a seen thing is, without its colour: its kind's name, or the perceiver's label
    for a thing of no kind the ontology knows."""
    return obj.category.replace("_", " ") if obj.category in KINDS else obj.words


def queries(subgoal: Subgoal, following: Sequence[Subgoal] = ()) -> list[tuple[str, float]]:
    """(phrase, weight) to look for: the subgoal's targets and the room it names, in full;
    the next subgoal's targets at NEXT_SHARE."""
    found = [(target_words(t), 1.0) for t in subgoal.targets]
    found += [(h.removeprefix("room:"), 1.0) for h in subgoal.hints if h.startswith("room:")]
    for later in following[:1]:
        found += [(target_words(t), NEXT_SHARE) for t in later.targets]
    return [(text, weight) for text, weight in found if text]


class SemanticPrior:
    """Similarities of phrases to object labels, kept for the episode (each pair embedded
    once)."""

    def __init__(self, grounder: Grounder | None, weight: float = WEIGHT) -> None:
        self.grounder = grounder
        self.weight = weight
        self._cache: dict[tuple[str, str], float] = {}

    def similarity(self, phrase: str, label: str) -> float:
        key = (phrase, label)
        if key not in self._cache:
            self._cache[key] = self.grounder.similarity(phrase, label) if self.grounder \
                else 0.0
        return self._cache[key]

    def prior(self, wanted: Iterable[tuple[str, float]],
              objects: Iterable[RememberedObject]) -> Prior | None:
        """The multiplier of a frontier by what stands near it; None when nothing seen
        relates to what is wanted (or there is no grounder), so gain alone decides."""
        if self.grounder is None or self.weight <= 0:
            return None
        wanted = list(wanted)
        relevant = []
        for obj in objects:
            if obj.position is None or not obj.credible:
                continue
            words = object_words(obj)
            score = max((weight * self.similarity(text, words) for text, weight in wanted),
                        default=0.0)
            value = self.weight * max(0.0, score - SIMILARITY_FLOOR) / (1.0 - SIMILARITY_FLOOR)
            if value > 0:
                relevant.append((obj.position, value))
        if not relevant:
            return None

        def multiplier(at: tuple[float, float]) -> float:
            # the best related thing near it, less the farther it stands
            best = max((value * (1.0 - math.dist(at, position) / NEAR_RADIUS)
                        for position, value in relevant
                        if math.dist(at, position) < NEAR_RADIUS), default=0.0)
            return 1.0 + best
        return multiplier


#: A frontier beside a thing the words place the target by (the landmark of "the chair in
#: front of the plant", a thing the perceiver said stands in the room named) scores up to
#: this much more: the evidence is of this episode's views, not of meaning.
EVIDENCE_WEIGHT = 1.0


def evidence_prior(anchors: Sequence[tuple[tuple[float, float], float]],
                   weight: float = EVIDENCE_WEIGHT) -> Prior | None:
    """The multiplier of a frontier by the seen things (position, share) the target is told
    by, less the farther they stand (none beyond NEAR_RADIUS); None without any."""
    if not anchors or weight <= 0:
        return None

    def multiplier(at: tuple[float, float]) -> float:
        best = max((share * (1.0 - math.dist(at, position) / NEAR_RADIUS)
                    for position, share in anchors
                    if math.dist(at, position) < NEAR_RADIUS), default=0.0)
        return 1.0 + weight * best
    return multiplier


def combined(*priors: Prior | None) -> Prior | None:
    """The product of the priors there are (None when there are none)."""
    present = [p for p in priors if p is not None]
    if len(present) <= 1:
        return present[0] if present else None

    def multiplier(at: tuple[float, float]) -> float:
        return math.prod(p(at) for p in present)
    return multiplier


#: A frontier whose nearest seen thing stands in another room than the one the words name
#: scores this share: that room is not where the target is, the corridor past it may lead
#: there ("the cabinet in the storage room" is not behind the kitchen's door).
ELSEWHERE_SHARE = 0.3


def rooms_named(subgoal: Subgoal) -> list[str]:
    """The rooms a subgoal places its targets in ("the cabinet in the storage room") or
    goes by ("go to the kitchen and find the sink")."""
    named = [*(t.place for t in subgoal.targets if t.place), *subgoal.hints]
    return list(dict.fromkeys(n.removeprefix("room:") for n in named if n.startswith("room:")))


def elsewhere_prior(objects: Iterable[RememberedObject], rooms: Sequence[str],
                    share: float = ELSEWHERE_SHARE) -> Prior | None:
    """The multiplier of a frontier by the room its nearest seen thing (within NEAR_RADIUS)
    stands in, where the perceiver tells rooms: ``share`` in a room none of ``rooms`` names,
    1.0 in one of them, in a corridor (no room type) or beside nothing seen; None when no
    room is named or no seen thing has a room (nothing to tell rooms by)."""
    placed = [(o.position, o.room) for o in objects if o.position is not None and o.credible]
    if not rooms or share >= 1.0 or not any(room for _, room in placed):
        return None

    def multiplier(at: tuple[float, float]) -> float:
        gap, room = min(((math.dist(at, position), room) for position, room in placed),
                        default=(math.inf, ""))
        elsewhere = gap < NEAR_RADIUS and room and not any(same_room(room, r) for r in rooms)
        return share if elsewhere else 1.0
    return multiplier
