"""Cutting an instruction into clauses: sentences, connectives ("then", "and finally"),
commas followed by a verb, and "and" followed by a verb."""

from __future__ import annotations

import re

from brainnav.language.words import VERBS, WORD, rx

SENTENCE = re.compile(r"[!?;:]+|\.(?!\d)|\n+")
CONNECTIVE = rx(r"""\b(?:
      and\s+then | and\s+after\s+that | and\s+afterwards? | and\s+finally | and\s+lastly
    | and\s+next | after\s+that | after\s+this | afterwards? | then | finally | lastly
    | thereafter | subsequently | once\s+there | once\s+you\s+are\s+there )\b""")
COMMA = re.compile(r",")
LEAD = rx(r"""(?:[\s,]+|\b(?:and|first|firstly|next(?!\s+to\b)|now|also|then|so|second|secondly
                 |third|thirdly|after|lastly|finally)\b)+""")
TRAIL = rx(r"(?:[\s,.;:!?]+|\b(?:first|firstly|please|too|now|then|and)\b)+$")
VERB_ALT = "|".join(sorted(VERBS, key=len, reverse=True))
AND_VERB = re.compile(rf"\band\s+(?=(?:{VERB_ALT})\b)")


# -------------------------------------------------------------------------- splitting
def pieces(pattern: re.Pattern[str], text: str, start: int, end: int) -> list[tuple[int, int]]:
    spans, at = [], start
    for m in pattern.finditer(text, start, end):
        spans.append((at, m.start()))
        at = m.end()
    spans.append((at, end))
    return spans


def trim(text: str, start: int, end: int) -> tuple[int, int]:
    """Drop leading connectives ("and", "first", "next") and trailing ones and punctuation."""
    while True:
        lead = LEAD.match(text, start, end)
        if lead and lead.end() > start:
            start = lead.end()
            continue
        trail = TRAIL.search(text, start, end)
        if trail and trail.start() < end:
            end = trail.start()
            continue
        return start, end


def starts_with_verb(text: str, start: int, end: int) -> bool:
    first = WORD.match(text, start, end)
    return bool(first and first.group() in VERBS)


def split(norm: str) -> list[tuple[int, int]]:
    """Clause spans, in order (see module doc for the splitting rules)."""
    clauses: list[tuple[int, int]] = []
    for s, e in pieces(SENTENCE, norm, 0, len(norm)):
        for s2, e2 in pieces(CONNECTIVE, norm, s, e):
            merged: list[tuple[int, int]] = []
            for ps, pe in pieces(COMMA, norm, s2, e2):
                ps, pe = trim(norm, ps, pe)
                if ps >= pe:
                    continue
                # a comma starts a new clause only when a verb follows ("..., pass by a room")
                if merged and not starts_with_verb(norm, ps, pe):
                    merged[-1] = (merged[-1][0], pe)
                else:
                    merged.append((ps, pe))
            for ms, me in merged:
                for cs, ce in pieces(AND_VERB, norm, ms, me):
                    cs, ce = trim(norm, cs, ce)
                    if cs < ce:
                        clauses.append((cs, ce))
    return clauses
