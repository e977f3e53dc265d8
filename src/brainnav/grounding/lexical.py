"""Spelling similarity: what grounding falls back to when no sentence embedder is installed.

Two phrases are compared word by word (after lower-casing, dropping articles and reducing
plurals to the singular) with character trigrams, so "bookshelfs" finds "bookshelf",
"trashcan" finds "trash can" and "blue bins" finds "blue bin". Spelling knows nothing of
meaning: "refrigerator" is not "fridge" here; that is what an embedder adds.
"""

from __future__ import annotations

import re
from functools import lru_cache

_WORD = re.compile(r"[a-z0-9]+")
#: Words that carry no content for matching a description ("the", "a", "of").
STOPWORDS = frozenset({"a", "an", "the", "of", "some", "any", "this", "that", "these",
                       "those", "my", "your", "our", "its", "one"})
_IRREGULAR: dict[str, str] = {
    "people": "person", "men": "man", "women": "woman", "children": "child",
    "shelves": "shelf", "bookshelves": "bookshelf", "knives": "knife", "leaves": "leaf",
    "feet": "foot", "mice": "mouse", "geese": "goose", "teeth": "tooth",
}
_NOT_PLURAL = ("ss", "us", "is", "ous")


def singular(word: str) -> str:
    """A word's singular by the regular English rules (and a few irregular plurals)."""
    if word in _IRREGULAR:
        return _IRREGULAR[word]
    if len(word) <= 3 or word.endswith(_NOT_PLURAL):
        return word
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith(("ches", "shes", "xes", "sses", "zes")):
        return word[:-2]
    if word.endswith("s"):
        return word[:-1]
    return word


def words(text: str) -> tuple[str, ...]:
    """The content words of a phrase: lower case, singular, articles dropped; "_" and "-"
    separate words ("trash_can" -> ("trash", "can"))."""
    return tuple(singular(w) for w in _WORD.findall(text.lower().replace("_", " "))
                 if w not in STOPWORDS)


def normalise(text: str) -> str:
    """The phrase as a comparable key: content words joined by one space."""
    return " ".join(words(text))


@lru_cache(maxsize=4096)
def _trigrams(word: str) -> frozenset[str]:
    padded = f"#{word}#"
    return frozenset(padded[i:i + 3] for i in range(len(padded) - 2)) or frozenset({padded})


def _dice(a: str, b: str) -> float:
    if a == b:
        return 1.0
    ta, tb = _trigrams(a), _trigrams(b)
    return 2.0 * len(ta & tb) / (len(ta) + len(tb))


def word_similarity(a: str, b: str) -> float:
    """Trigram Dice of two words (1.0 when equal)."""
    return _dice(a, b)


def lexical_similarity(a: str, b: str) -> float:
    """How alike two phrases are by spelling, in [0, 1]; 1 when their normal forms agree.

    The larger of (i) a soft word overlap: each word's best match among the other phrase's
    words, averaged over both phrases, and (ii) the trigram Dice of the phrases with spaces
    removed, which joins split compounds ("trash can" / "trashcan").
    """
    wa, wb = words(a), words(b)
    if not wa or not wb:
        return 0.0
    if wa == wb:
        return 1.0
    soft = (sum(max(word_similarity(x, y) for y in wb) for x in wa)
            + sum(max(word_similarity(y, x) for x in wa) for y in wb)) / (len(wa) + len(wb))
    joined = _dice("".join(wa), "".join(wb))
    return max(soft, joined)


__all__ = ["STOPWORDS", "lexical_similarity", "normalise", "singular", "word_similarity",
           "words"]
