"""Whether two instructions ask for the same walk: the words that change where it goes.

Sentence embeddings place "find the blue bin" and "find the red bin" (cosine 0.83), "turn left"
and "turn right" (0.89) closer than true paraphrases such as "go to the blue trash can" and
"head over to the blue bin" (0.58). So similarity alone never decides: the content slots of the
two instructions must agree first. A slot is what changes the walk: colours, numbers, ordinals,
directions, negations, spatial relations, extremes, sizes, the kind of motion (pass, follow)
and the objects named, in order. Objects the ontology knows are compared by kind ("bin" is a
trash can); other nouns ("fire extinguisher") are grounded with :func:`ground_kind` or, failing
that, compared by the grounder's similarity.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from brainnav import ontology
from brainnav.grounding import Grounder, ground_kind, normalise
from brainnav.grounding.lexical import singular

#: Two unknown nouns name the same thing at this similarity or above ("hallway"/"corridor"
#: 0.83 with MiniLM; "microwave"/"refrigerator" 0.40, "fire extinguisher"/"printer" 0.25).
SAME_NOUN = 0.7

_TOKEN = re.compile(r"\d+(?:\.\d+)?(?:st|nd|rd|th)?|[a-z]+")


def _split(text: str) -> list[str]:
    return text.split()


_NUMBERS = {w: str(n) for n, w in enumerate(_split(
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen "
    "fifteen sixteen seventeen eighteen nineteen twenty"))}
_NUMBERS.update({"a couple": "2", "half": "0.5", "twice": "2"})
_ORDINALS = {w: str(n) for n, w in enumerate(_split(
    "zeroth first second third fourth fifth sixth seventh eighth ninth tenth")) if n}
_ORDINALS["last"] = "last"
#: word -> (slot, value): every word that changes where an instruction goes.
_CLASSES: dict[str, tuple[str, str]] = {}
for _slot, _groups in {
    "direction": {"left": "left", "right": "right",
                  "forward": "forward forwards ahead straight front",
                  "back": "back backward backwards behind around reverse rear"},
    "negation": {"not": "not no never without avoid except instead nor"},
    "motion": {"pass": "past pass passes passing passed beyond through",
               "follow": "follow follows following along"},
    "relation": {"near": "near next beside by close nearby alongside",
                 "opposite": "opposite across facing", "under": "under below beneath underneath",
                 "above": "above atop top", "between": "between", "inside": "inside within"},
    "extreme": {"far": "far farthest furthest farther", "nearest": "nearest closest"},
    "size": {"big": "big large huge giant", "small": "small little tiny",
             "tall": "tall high", "short": "short low"},
    "unit": {"m": "metre metres meter meters m", "step": "step steps pace paces",
             "degree": "degree degrees", "foot": "foot feet"},
}.items():
    for _value, _names in _groups.items():
        for _name in _split(_names):
            _CLASSES[_name] = (_slot, _value)

#: Words that carry no slot: verbs of going, function words, politeness, units.
_FILLER = frozenset(_split("""
a an the this that these those there here it its your you my me i we us our please robot
now then and or but so after before once when whenever until till while as if soon
to toward towards into onto up down over at in on of for from with off out about
go goes going went walk walks walking head heads move moves proceed drive travel navigate run
come get make turn turns turning take find locate look looking search seek spot reach arrive
approach stop stopping wait stay halt stand keep continue carry let see where is are be
way thing one side some any just all can could would will should must do does
again more bit finally
""")) - set(_ORDINALS)


@dataclass(frozen=True, slots=True)
class Slots:
    """What an instruction says that changes the walk, each in the order it was said."""

    values: tuple[tuple[str, tuple[str, ...]], ...]  # (slot, values) for fixed-vocabulary slots
    objects: tuple[str, ...]  # ontology kinds, or "?words" for nouns no kind was found for

    def get(self, slot: str) -> tuple[str, ...]:
        return dict(self.values).get(slot, ())


def _words(text: str) -> list[str]:
    text = text.lower().replace("n't", " not").replace("_", " ").replace("-", " ")
    return _TOKEN.findall(text)


def _collapse(values: list[str]) -> tuple[str, ...]:
    """Consecutive repeats said once ("straight ahead" is one forward)."""
    out: list[str] = []
    for v in values:
        if not out or out[-1] != v:
            out.append(v)
    return tuple(out)


def slots(instruction: str, grounder: Grounder) -> Slots:
    """The content slots of an instruction."""
    text = " ".join(_words(instruction))
    mentions = ontology.find_mentions(text)
    covered: list[tuple[int, int, str]] = [(m.start, m.end, m.category) for m in mentions]
    found: dict[str, list[str]] = {}
    objects: list[tuple[int, str]] = [(m.start, m.category) for m in mentions]
    pending: list[tuple[int, str]] = []  # leftover content words (position, word)

    def flush() -> None:
        if pending:
            phrase = " ".join(w for _, w in pending)
            kind = ground_kind(phrase, grounder)
            objects.append((pending[0][0], kind.kind if kind else "?" + normalise(phrase)))
            pending.clear()

    words = [(m.start(), m.group()) for m in re.finditer(r"\S+", text)]
    i = 0
    while i < len(words):
        start, word = words[i]
        pair = f"{word} {words[i + 1][1]}" if i + 1 < len(words) else ""
        if any(a <= start < b for a, b, _ in covered):  # part of an object's name
            flush()
            i += 1
            continue
        if pair == "far end":  # the far end of the room is its farthest part
            found.setdefault("extreme", []).append("far")
            flush()
            i += 2
            continue
        if pair in ontology.COLOUR_WORDS or pair in _NUMBERS:
            slot, value = ("colour", ontology.COLOUR_WORDS[pair]) if pair in \
                ontology.COLOUR_WORDS else ("number", _NUMBERS[pair])
            found.setdefault(slot, []).append(value)
            i += 2
            continue
        if word in ontology.COLOUR_WORDS:
            found.setdefault("colour", []).append(ontology.COLOUR_WORDS[word])
        elif re.fullmatch(r"\d+(st|nd|rd|th)", word):
            found.setdefault("ordinal", []).append(word[:-2])
        elif word in _ORDINALS:
            found.setdefault("ordinal", []).append(_ORDINALS[word])
        elif re.fullmatch(r"\d+(\.\d+)?", word) or word in _NUMBERS:
            found.setdefault("number", []).append(_NUMBERS.get(word, word))
        elif word in _CLASSES:
            slot, value = _CLASSES[word]
            found.setdefault(slot, []).append(value)
        elif word not in _FILLER:
            pending.append((start, singular(word)))
            i += 1
            continue
        flush()
        i += 1
    flush()
    found["number"] = [str(float(v)) for v in found.get("number", [])]
    values = tuple(sorted((slot, _collapse(v)) for slot, v in found.items() if v))
    return Slots(values, tuple(kind for _, kind in sorted(objects)))


def _same_object(a: str, b: str, grounder: Grounder) -> bool:
    if a == b:
        return True
    if a.startswith("?") and b.startswith("?"):
        return grounder.similarity(a[1:], b[1:]) >= SAME_NOUN
    return False


def slots_agree(a: str, b: str, grounder: Grounder) -> str | None:
    """None when the two instructions say the same in every slot, else the first slot that
    differs (its name, for logs: "colour", "objects", ...)."""
    first, second = slots(a, grounder), slots(b, grounder)
    if dict(first.values) != dict(second.values):
        names = dict(first.values).keys() | dict(second.values).keys()
        return next(n for n in sorted(names) if first.get(n) != second.get(n))
    if len(first.objects) != len(second.objects) or not all(
            _same_object(x, y, grounder) for x, y in zip(first.objects, second.objects,
                                                          strict=True)):
        return "objects"
    return None


def canonical(instruction: str) -> str:
    """The instruction with each object the ontology knows named by its kind ("look for the
    rucksack" -> "look for the backpack"), so similarity weighs how it is said, not which
    synonym (the slots have checked the kinds already)."""
    text = " ".join(_words(instruction))
    out, last = [], 0
    for mention in ontology.find_mentions(text):
        out.append(text[last:mention.start])
        out.append(ontology.describe_category(mention.category))
        last = mention.end
    out.append(text[last:])
    return "".join(out)


def choose_paraphrase(instruction: str, candidates: Sequence[str], grounder: Grounder,
                      min_score: float, min_margin: float) -> tuple[int, float] | None:
    """Which candidate ``instruction`` paraphrases: (index, similarity), or None.

    Only candidates whose slots agree count; the most similar of them must reach
    ``min_score`` and beat the next agreeing one by ``min_margin``."""
    agreeing = [i for i, c in enumerate(candidates)
                if slots_agree(instruction, c, grounder) is None]
    if not agreeing:
        return None
    scored = sorted(((grounder.similarity(canonical(instruction), canonical(candidates[i])), i)
                     for i in agreeing),
                    key=lambda pair: (-pair[0], pair[1]))
    score, best = scored[0]
    runner_up = scored[1][0] if len(scored) > 1 else 0.0
    if score < min_score or score - runner_up < min_margin:
        return None
    return best, score


__all__ = ["SAME_NOUN", "Slots", "canonical", "choose_paraphrase", "slots", "slots_agree"]
