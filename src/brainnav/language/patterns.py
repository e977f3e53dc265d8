"""The regular expressions of the rule parser: route phrases, motions, relations, colours."""

from __future__ import annotations

import re

from brainnav.language.words import COLOUR_ALT, NUMBER, UNIT_WORDS, rx, wordset
from brainnav.types import MacroAction

# -------------------------------------------------------------------------- patterns
PREAMBLE = rx(r"""
      \b(?:follow|do|execute|perform|carry\s+out|complete)\s+(?:these|the\s+following|this|my
         |the|following|those)?\s*(?:steps|instructions|directions|commands|moves|movements
         |actions|sequence(?:\s+of\s+\w+)?)\b
    | \b(?:do\s+)?the\s+following\b
    | \bhere\s+(?:is|are)\s+(?:the\s+|your\s+)?(?:steps|instructions|directions)\b""")
CORRIDOR = rx(r"""\b(?:(?:down|along|through|across|up|into|in|follow(?:s|ing)?)\s+)?
    (?:the\s+|this\s+|that\s+|a\s+)?(?:(?:main|side|long|next|other|same)\s+)?
    (?:hallway|corridor|hall|aisle|passageway|passage|walkway)s?\b""")
BEND = rx(r"\b(?:round|around)\s+(?:the\s+|a\s+)?(?:corner|bend)s?\b")
ENTER_ROOM = rx(r"""\b(?:enter(?:s|ing)?|go\s+into|walk\s+into|get\s+into|step\s+into|into)
    \s+(?:the\s+|a\s+|this\s+)?(?P<room>room|lab|laboratory|office|classroom)\b(?!')""")
EXIT_ROOM = rx(r"""\b(?:leave|leaving|get\s+out\s+of|go\s+out\s+of|walk\s+out\s+of|out\s+of)
    \s+(?:the\s+|this\s+)?(?:room|lab|laboratory|office|classroom)\b(?!')""")
PASS = rx(rf"""\b(?:
      (?P<n>{NUMBER})\s+(?P<u>metres?|meters?|m|steps?|paces?)\s+(?:past|beyond|after)
    | pass(?:es|ing|ed)?(?:\s+by)?
    | (?:go(?:es|ing)?|walk(?:s|ing)?|move|drive|get|keep\s+going|carry\s+on|continue)
      \s+(?:past|beyond)
    | past | beyond)\s+(?:the\s+|an?\s+|some\s+|several\s+|two\s+)?""")
ROOM = rx(r"(?:rooms?|offices?|labs?|laborator(?:y|ies)|classrooms?)\b(?!')")
AVOID = rx(r"""\b(?:avoid(?:s|ing)?|(?:go(?:es|ing)?|get|walk(?:s|ing)?|move|steer|drive
    |navigate)\s+a?round|steer\s+clear\s+of|dodge|detour\s+around|bypass|circumvent|mind
    |watch\s+out\s+for|look\s+out\s+for|be\s+careful\s+of)
    \s+(?:the\s+|an?\s+|any\s+|all\s+|that\s+|this\s+)?""")
OBSTACLE = rx(r"""(?:obstacles?|obstructions?|barriers?|blockages?|collisions?|things?|stuff
    |whatever(?:'s|\s+is)?|them|it|that)(?:\s+(?:in|on)\s+(?:the|your)\s+(?:way|floor))?\b""")
#: "boxes in the way": a thing named as something to get round, not a target
IN_THE_WAY = rx(r"\s+(?:(?:lying|left)\s+)?(?:in|on)\s+(?:the|your)\s+(?:way|floor|path)\b")
FOLLOW = rx(r"""\b(?:follow(?:s|ing)?|track(?:s|ing)?|tail|chase|shadow|accompany|go\s+after
    |keep\s+up\s+with|walk\s+behind|walk\s+with|stay\s+with|stick\s+with
    |tag\s+along(?:\s+(?:behind|with))?)\b""")
BETWEEN = rx(r"""\b(?:(?:in\s+)?(?:the\s+)?(?:middle|midpoint|centre|center)\s+(?:point\s+)?
    (?:between|of)|midway\s+between|halfway\s+between|(?:in\s+)?between)\b
    (?:\s+(?:the\s+|these\s+|those\s+)?(?P<two>two|both)\b)?""")


def turn_pattern(side: str) -> re.Pattern[str]:
    return rx(rf"""\b(?:
          (?:turn|rotate|veer|bear|swing|steer|go|head|move)\s+(?:to\s+)?(?:the\s+|your\s+)?{side}
          (?!\s+(?:front|back|rear|hand|side|corner))
        | (?:make|take|hang|do)\s+a\s+{side}(?:\s+turn)?
        | {side}\s+turn
        | turn\s+(?:by\s+)?90(?:\s+degrees)?\s+(?:to\s+(?:the\s+|your\s+)?)?{side})
        (?:\s+(?P<times>once|twice|thrice|{NUMBER}\s+times))?\b""")


MOTION_PATTERNS: tuple[tuple[MacroAction, re.Pattern[str]], ...] = (
    (MacroAction.TURN_AROUND, rx(rf"""\b(?:
          (?:turn|spin|rotate|swing)\s+(?:yourself\s+)?(?:a)?round | turn\s+back | turn\s+about
        | (?:make\s+a\s+|do\s+a\s+)?u\s*turn | about\s+face
        | (?:turn|rotate|spin)\s+(?:by\s+)?180(?:\s+degrees)?
        | face\s+the\s+other\s+way)
        (?:\s+(?P<times>once|twice|thrice|{NUMBER}\s+times))?\b""")),
    (MacroAction.TURN_LEFT, turn_pattern("left")),
    (MacroAction.TURN_RIGHT, turn_pattern("right")),
)
LINEAR = rx(rf"""\b(?:(?:move|go|walk|drive|step|head|advance|proceed|travel|roll|run|continue
        |keep\s+going|keep\s+moving|take|make)\s+)?
    (?:(?P<pre>{NUMBER})\s+(?P<preu>{UNIT_WORDS})\s+)?
    (?P<dir>forwards?|ahead|straight(?:\s+ahead|\s+on)?|onwards?|backwards?|back(?:\s+up)?
        |in\s+reverse|reverse)
    (?:\s+(?:by\s+|for\s+)?(?P<post>{NUMBER})\s+(?P<postu>{UNIT_WORDS}))?
    (?:\s+(?P<times>once|twice|thrice|{NUMBER}\s+times))?\b""")
FORWARD_ALONE = rx(r"\b(?:advance|keep\s+going|keep\s+moving|go\s+on|move\s+on)\b")
STOP = rx(r"""\b(?:come\s+to\s+a\s+(?:stop|halt)|stop(?:\s+(?:there|here|moving))?|halt
    |freeze|stand\s+still|stay\s+(?:still|put|there|here|where\s+you\s+are)
    |wait(?:\s+(?:there|here|where\s+you\s+are))?|park)\b""")

#: "on the left of the sofa" is a relation to the sofa (targets.LANDMARK_HOW), not a side of
#: the way; "the left side of the room" still is one
_NOT_OF_THING = (r"(?!\s+of\s+(?:the\s+|a\s+|an\s+|this\s+|that\s+)?"
                 r"(?!(?:the|a|an|this|that|room|corridor|hallway|hall|lab|office|way|path"
                 r"|aisle|building)\b))")
REL_PRE = r"(?:(?:on|to|at|in|towards?)\s+)?(?:the\s+|your\s+|my\s+)?"
REL_SIDE = r"(?:\s+(?:hand\s+)?(?:side|corner|direction))?"
RELATIONS: tuple[tuple[str, re.Pattern[str]], ...] = tuple(
    (name, rx(rf"\b(?:{body})\b")) for name, body in (
        ("left_front", rf"{REL_PRE}(?:left\s+front|front\s+left){REL_SIDE}"),
        ("right_front", rf"{REL_PRE}(?:right\s+front|front\s+right){REL_SIDE}"),
        ("left_back", rf"{REL_PRE}(?:left\s+(?:back|rear)|(?:back|rear)\s+left){REL_SIDE}"),
        ("right_back", rf"{REL_PRE}(?:right\s+(?:back|rear)|(?:back|rear)\s+right){REL_SIDE}"),
        ("left", r"(?:on|to|at|towards?)\s+(?:the\s+|your\s+|my\s+)?left(?:\s+hand)?(?:\s+side)?"
                 rf"{_NOT_OF_THING}|left\s+hand\s+side{_NOT_OF_THING}|your\s+left"),
        ("right", r"(?:on|to|at|towards?)\s+(?:the\s+|your\s+|my\s+)?right(?:\s+hand)?(?:\s+side)?"
                  rf"{_NOT_OF_THING}|right\s+hand\s+side{_NOT_OF_THING}|your\s+right"),
        ("back", r"behind\s+(?:you|me|us|the\s+robot)"
                 r"|(?:at|to|on)\s+(?:the\s+|your\s+)?(?:back|rear)(?:\s+side)?(?!\s+of)"),
        ("front", r"in\s+front\s+of\s+(?:you|me|us|the\s+robot)"
                  r"|(?:straight\s+)?ahead(?:\s+of\s+(?:you|me|us))?"
                  r"|in\s+front(?!\s+of)|(?:at|to|on)\s+(?:the\s+|your\s+)?front(?:\s+side)?(?!\s+of)"),
    ))

GARMENT = (r"(?:shirt|t\s+shirt|tshirt|jacket|coat|clothes|clothing|top|dress|sweater|hoodie"
            r"|jumper|outfit|shoes|hat|trousers|pants|uniform)")
POST_COLOUR = (
    rx(rf"""\s+(?:(?:who|that|which)\s+(?:is|are)\s+)?(?:(?:dressed|clothed|clad)\s+in|in|wearing
        |coloured|colored|painted)\s+(?:an?\s+|the\s+|all\s+)?(?P<c>{COLOUR_ALT})
        (?:\s+{GARMENT})?\b"""),
    rx(rf"\s+(?:who\s+(?:is\s+)?)?(?:with|has|having)\s+(?:an?\s+|the\s+)?(?P<c>{COLOUR_ALT})"
        rf"\s+{GARMENT}\b"),
    rx(rf"\s+(?:that|which)\s+(?:is|are)\s+(?P<c>{COLOUR_ALT})\b"),
)
# words after a noun that make a following noun a landmark of it ("the table with a vase")
QUALIFIER_WORDS = wordset("""with where that which on near next beside by under behind at
    holding containing having has against in of below above beneath close carrying placed
    sits stands sitting standing closest nearest farthest furthest underneath atop alongside
    besides nearby upon""")
SEPARATOR_WORDS = frozenset({"and", "or", "then", "plus"})
NEAR_TAIL = rx(r"""(?:\s+(?:is|are|sits|stands|was))?(?:\s+(?:placed|located|put|kept|standing
    |sitting|resting|lying))?(?:\s+on\s+(?:it|top(?:\s+of\s+it)?))?""")
AT_LANDMARK = rx(r"""\s+(?:at|when\s+you\s+(?:reach|get\s+to|see|arrive\s+at)
    |once\s+you\s+(?:reach|get\s+to)|after|upon\s+reaching)\b""")
PRONOUN = re.compile(r"\b(?:them|him|her|it|that\s+one|this\s+one)\b")


# ------------------------------------------------------------- ways, ends and spatial words
_WAY = r"(?:hallway|corridor|hall|aisle|passage(?:way)?|walkway|path|road|track|way)"
_PLACE = rf"(?:{_WAY}|room|lab|laboratory|office|wall|row|line)"
#: "along the wall", "follow the corridor": keep going the way the building leads
ALONG_LEAD = rx(rf"""\b(?:
      follow(?:s|ing)? | hug(?:s|ging)? | keep\s+following
    | (?:walk|go|move|drive|stay|head|run|travel)(?:s|es|ing)?
      \s+(?:along|beside|next\s+to|close\s+to|by)
    | (?:keep|carry|continue|proceed)(?:s|ing)?(?:\s+(?:going|walking|moving|driving|heading|on))?
      \s+(?:along|down|up|through|to))
    \s+(?:the\s+|this\s+|that\s+|a\s+|your\s+)?(?:(?:left|right)(?:\s+hand)?\s+)?
    (?P<what>walls?|{_WAY}s?|line|edge)\b""")
#: "until you reach ...", "till you see ...": what ends an ALONG
UNTIL = rx(r"""\b(?:until|till|til|untill)\s+(?:you(?:'ve|\s+have|\s+are)?\s+|it\s+|we\s+)?
    (?:(?P<see>see|spot|notice|can\s+see|find|come\s+across)
      |reach(?:ed)?|get\s+to|got\s+to|arrive\s+at|come\s+to|hit|are\s+(?:at|by|next\s+to)
      |pass(?:ed)?|are\s+past|run\s+into|bump\s+into)?\b""")
#: what an ALONG may run to instead of an object: the end of the way, or a wall ahead
WAY_END = rx(rf"""\s*(?:the\s+|a\s+)?(?:
      (?:very\s+)?end(?:\s+of\s+(?:the\s+|this\s+)?(?P<of>{_PLACE}))?
    | dead\s+end | wall | (?:the\s+)?{_WAY}\s+ends? | it\s+ends
    | (?:you\s+)?can(?:'t|not)\s+go\s+(?:any\s+)?(?:further|farther|on))\b""")
#: "walk to the end of the hallway" with no object: an ALONG to the end
TO_WAY_END = rx(rf"""\b(?:to|towards?|all\s+the\s+way\s+to)\s+the\s+(?:very\s+|far\s+|other\s+)?
    end(?:\s+of\s+(?:the\s+|this\s+)?(?P<of>{_PLACE}))?\b""")
#: "the table at the far end (of the room)", "the chair closest to you"
EXTREME = rx(rf"""\b(?:
      (?:at|on|in|to|towards?|by)\s+the\s+(?:(?P<which>far|near|other|very|opposite)\s+)?end
      (?:\s+of\s+(?:the\s+|this\s+|that\s+)?(?P<of>{_PLACE}))?
    | (?P<far>farthest|furthest)\s+(?:away(?:\s+from\s+(?:you|me|here))?|from\s+(?:you|me|here))
    | (?P<near>nearest|closest)\s+to\s+(?:you|me|here|the\s+robot))\b""")
#: "for 5 metres" on a way with no motion word ("walk along the corridor for 5 metres")
FOR_DISTANCE = rx(rf"\b(?:for\s+)?(?P<n>{NUMBER})\s+(?P<u>metres?|meters?|m)\b")

#: Rooms are places, not objects the robot can see: "the fridge in the kitchen", "past the
#: storage room". A room named with "room" ("the copy room") is taken before object words
#: ("copy" is not the copier); a one-word room after the route phrases that use it ("enter the
#: lab").
ROOM_COMPOUND = rx(r"""\b(?:the\s+|a\s+|this\s+|that\s+)?(?P<room>(?:storage|break|meeting
    |copy|print|living|dining|waiting|conference|server|staff|common|tea|bath|rest|mail|class
    |changing|utility|computer|reading|music|play|store|supply|coffee|seminar|control)
    \s+room)s?\b""")
ROOM_WORD = rx(r"""\b(?:the\s+|a\s+|this\s+|that\s+)?(?P<room>kitchen(?:ette)?|office|lab
    |laboratory|library|reception|lounge|lobby|washroom|bathroom|restroom|workshop|canteen
    |cafeteria|foyer|studio|classroom|bedroom|entrance\s+hall)s?
    (?:'s(?=\s+(?:somewhere|over|around|down|up|just|on|off|at|in|near|by|next|through)))?
    \b(?!')""")
#: "someone left a blue bike in the storage room, ...": a clause that tells where something is
NARRATIVE = rx(r"""^\s*(?:(?:someone|somebody|i|we|they|he|she|you)\s+(?:have\s+|has\s+)?
    (?:just\s+)?)?(?:left|dropped|put|placed|forgot|parked|hid|moved|stored|lost)\b""")
#: "... go find it", "can you go get to it": the thing a narrative clause told of
FIND_IT = rx(r"""\b(?:find|get|reach|fetch|bring|grab|locate|go\s+to|get\s+to|look\s+for
    |search\s+for|bring\s+me)\s+(?:it|them|that(?:\s+one)?)\b
    | \b(?:go|get|head|walk|move|drive|come|take\s+me)\s+(?:over\s+)?there\b""")


#: Where in the building a thing stands, said after it: "the bookshelf against the wall", "the
#: trash can in the corner", "the table in the middle of the room" (away from every wall);
#: "" for the room the robot is in ("count the chairs in the room"),
#: which narrows nothing. The free-space belief tells walls and corners (rule_match).
PLACE_PHRASES: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("corner", rx(r"""\b(?:over\s+)?(?:in|into|at|by|near|from|of)\s+(?:the\s+|a\s+|that\s+
        |one\s+)?(?:(?:far|back|left|right|front|other|opposite|near|rear)\s+)?
        (?:(?:left|right)\s+)?(?:hand\s+)?corner(?:\s+of\s+(?:the\s+|this\s+)?(?:room|lab
        |office|space))?\b""")),
    ("wall", rx(r"""\b(?:over\s+)?(?:(?:right\s+|up\s+)?against|along|by|beside|next\s+to
        |on|near|close\s+to|at|touching)\s+(?:the\s+|a\s+|that\s+)?(?:(?:far|back|left|right
        |side|front|other|opposite|near|rear)\s+)?walls?\b""")),
    ("middle", rx(r"""\b(?:in|at)\s+the\s+(?:very\s+)?(?:middle|centre|center)\s+of\s+(?:the\s+
        |this\s+)?(?:room|space|area|lab|office|floor)\b""")),
    ("", rx(r"""\b(?:in|inside|within|around)\s+(?:the|this|that|here|your|my)\s+(?:room|space
        |area|place)\b | \bin\s+here\b | \bof\s+(?:the|this|that)\s+(?:room|space|area)\b""")),
)
#: How a target stands to its landmark, from the words between them; first match wins.
LANDMARK_HOW: tuple[tuple[str, re.Pattern[str]], ...] = tuple(
    (name, rx(rf"\b(?:{body})\b")) for name, body in (
        ("closest", r"closest|nearest"),
        ("farthest", r"farthest|furthest"),
        ("in_front_of", r"in\s+front\s+of|(?:on\s+)?the\s+(?:near|close|front)\s+side\s+of"),
        ("behind", r"behind|in\s+back\s+of|at\s+the\s+back\s+of|beyond"
                   r"|(?:on\s+)?the\s+(?:far|other|back)\s+side\s+of"),
        ("under", r"under|underneath|beneath|below"),
        ("left_of", r"(?:(?:on|to)\s+the\s+)?left(?:\s+hand)?(?:\s+side)?\s+of"),
        ("right_of", r"(?:(?:on|to)\s+the\s+)?right(?:\s+hand)?(?:\s+side)?\s+of"),
        ("on", r"on\s+top\s+of|on|atop|upon|above"),
        ("next_to", r"next\s+to|beside|besides|by|near|nearby|close\s+to|alongside|against|at"),
    ))
