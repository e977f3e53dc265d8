"""Free words a model answered, grounded to the ontology only where they truly fit.

A model names things in its own words ("red fire extinguisher next to the door", "door
handle"). Both model-backed modules (the planner's targets, the vision model's objects) map
such words to an ontology kind with :func:`kind_of`, and only when the head noun of the phrase
is one: a kind named in a qualifier never becomes the thing's kind, so nothing is forced into
the closed vocabulary.
"""

from __future__ import annotations

import re

from brainnav.ontology import COLOUR_WORDS, find_mentions

# words after which the rest of a description says where the thing is, not what it is
_QUALIFIERS = frozenset({"with", "where", "that", "which", "on", "near", "next", "beside",
                         "by", "under", "behind", "at", "in", "from", "of", "between",
                         "opposite", "across", "against", "beyond", "past", "above", "below",
                         "outside", "inside", "close", "to"})
_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")


def kind_of(phrase: str) -> str | None:
    """The ontology kind a free description is, or None: only when the head noun is one.

    "row of chairs by the door" is a chair row and "office chair" a chair, but "door handle"
    is no door and "fire extinguisher next to the door" no door either: a kind named only in
    a qualifier never becomes the target's kind.
    """
    text = phrase.lower()
    mentions = find_mentions(text)
    words = [(m.start(), m.end(), m.group()) for m in _WORD.finditer(text)]
    covered = [(m.start, m.end) for m in mentions]
    head_end = 0
    for start, end, word in words:
        inside = any(s <= start and end <= e for s, e in covered)
        if word in _QUALIFIERS and not inside and head_end:
            break
        head_end = end
    heads = [m for m in mentions if m.start < head_end]
    if not heads or heads[-1].end < head_end:
        return None
    return heads[-1].category


def slug(words: str) -> str:
    """The head words of a free label as a category slug, colour words and articles dropped:
    "the red fire hydrant next to the door" -> "fire_hydrant"."""
    kept: list[str] = []
    for word in _WORD.findall(words.lower()):
        if word in _QUALIFIERS and kept:
            break
        if word in COLOUR_WORDS or word in _ARTICLES:
            continue
        kept.append(word)
    return "_".join(kept) or "object"


_ARTICLES = frozenset({"a", "an", "the", "some", "this", "that"})

__all__ = ["kind_of", "slug"]
