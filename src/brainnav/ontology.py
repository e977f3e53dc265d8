"""The object ontology: kinds of things the robot can find, their words, colours and names.

Everything here is data plus longest-match lookup, so the rule decision center, the instruction
parser, memory and perceivers that return free text ("blue plastic bin") all ground words to the
same canonical kinds. The simulator imports this module to know which kinds it draws (its
library adds shapes, sizes and RGBA values); nothing here knows of the simulator.
"""

from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class ObjectKind:
    """One kind of object: its canonical name, broader kinds it answers to, plain words."""

    name: str
    kind_of: tuple[str, ...] = ()  # broader kinds this one also counts as (a chair row is a chair)
    description: str = ""  # how a scene description or prompt calls one ("a trash can")


#: The canonical kinds, in a stable order (the simulator draws each of them).
KINDS: dict[str, ObjectKind] = {k.name: k for k in (
    ObjectKind("chair", description="a chair"),
    ObjectKind("chair_row", ("chair",), "a row of chairs"),
    ObjectKind("table", description="a table"),
    ObjectKind("trash_can", ("bin",), "a trash can"),
    ObjectKind("plant", description="a pot of green plants"),
    ObjectKind("flowerpot", ("plant",), "a flowerpot"),
    ObjectKind("cabinet", description="a cabinet"),
    ObjectKind("box", description="a cardboard box"),
    ObjectKind("window", description="a window"),
    ObjectKind("door", description="a door"),
    ObjectKind("staircase", description="a staircase"),
    ObjectKind("person", description="a person"),
    ObjectKind("intersection", description="an intersection marked on the floor"),
    ObjectKind("bookshelf", ("shelf",), "a bookshelf"),
    ObjectKind("backpack", description="a backpack"),
    ObjectKind("sofa", description="a sofa"),
    ObjectKind("whiteboard", description="a whiteboard"),
    ObjectKind("fire_extinguisher", description="a fire extinguisher"),
    ObjectKind("printer", description="a printer"),
    ObjectKind("copier", ("printer",), "a photocopier"),
    ObjectKind("monitor", description="a computer monitor"),
    ObjectKind("laptop", description="a laptop"),
    ObjectKind("tv", description="a television"),
    ObjectKind("lamp", description="a floor lamp"),
    ObjectKind("desk_lamp", ("lamp",), "a desk lamp"),
    ObjectKind("clock", description="a wall clock"),
    ObjectKind("sign", description="a sign"),
    ObjectKind("wall_sign", ("sign",), "a sign on the wall"),
    ObjectKind("wet_floor_sign", ("sign",), "a wet floor sign"),
    ObjectKind("notice_board", description="a notice board"),
    ObjectKind("radiator", description="a radiator"),
    ObjectKind("elevator", description="a lift"),
    ObjectKind("water_dispenser", description="a water dispenser"),
    ObjectKind("vending_machine", description="a vending machine"),
    ObjectKind("coat_rack", description="a coat rack"),
    ObjectKind("umbrella_stand", description="an umbrella stand"),
    ObjectKind("bench", description="a bench"),
    ObjectKind("bicycle", description="a bicycle"),
    ObjectKind("suitcase", description="a suitcase"),
    ObjectKind("cactus", ("plant",), "a cactus"),
    ObjectKind("tall_plant", ("plant",), "a tall leafy plant"),
    ObjectKind("potted_tree", ("plant",), "a potted tree"),
    ObjectKind("fridge", description="a fridge"),
    ObjectKind("microwave", description="a microwave"),
    ObjectKind("oven", description="a stove with an oven"),
    ObjectKind("sink", description="a sink"),
    ObjectKind("toilet", description="a toilet"),
    ObjectKind("bed", description="a bed"),
    ObjectKind("piano", description="a piano"),
    # a desk is a table (say "the table" and a desk will do), but "the desk" is not any table
    ObjectKind("desk", ("table",), "a desk"),
)}

#: Colour keys objects are described with (the simulator gives each an RGBA value).
COLOURS: tuple[str, ...] = (
    "white", "light_grey", "grey", "dark_grey", "black", "red", "orange", "yellow", "green",
    "dark_green", "blue", "light_blue", "purple", "pink", "brown", "wood", "beige", "cardboard",
    "terracotta", "skin", "metal", "glass",
)

#: Canonical category -> the words and phrases that name it (singular; plurals are derived).
CATEGORY_SYNONYMS: dict[str, tuple[str, ...]] = {
    "chair": ("chair", "seat", "stool", "office chair", "armchair"),
    "chair_row": ("chair row", "row of chairs", "chairs in a row", "line of chairs",
                  "row of seats", "seats in a row", "line of seats", "chairs lined up"),
    "table": ("table", "work table", "workbench"),
    "trash_can": ("trash can", "trash bin", "trashcan", "bin", "garbage can", "garbage bin",
                  "rubbish bin", "waste basket", "wastebasket", "waste bin", "dustbin",
                  "recycling bin", "litter bin", "trash"),
    "plant": ("plant", "pot of green plants", "pot of plants", "potted plant", "green plant",
              "greenery", "houseplant", "pot plant"),
    "flowerpot": ("flowerpot", "flower pot", "vase", "potted flowers", "pot of flowers",
                  "plant pot", "pot", "flowers"),
    "cabinet": ("cabinet", "cupboard", "locker", "filing cabinet", "file cabinet", "wardrobe"),
    "box": ("box", "carton", "package", "cardboard box", "parcel", "crate"),
    "window": ("window",),
    "door": ("door", "doorway", "entrance", "exit", "gate"),
    "staircase": ("staircase", "stairs", "stairway", "steps", "stairwell", "flight of stairs",
                  "flight of steps"),
    "person": ("person", "people", "man", "woman", "human", "someone", "somebody",
               "pedestrian", "guy", "lady", "boy", "girl", "individual"),
    "intersection": ("intersection", "crossing", "junction", "crossroads", "crossroad",
                     "center of the lab", "centre of the lab", "center of the laboratory",
                     "centre of the laboratory", "middle of the lab",
                     "middle of the laboratory", "lab center", "lab centre"),
    "bookshelf": ("bookshelf", "shelf", "bookcase", "book shelf", "shelves", "bookshelves"),
    "backpack": ("backpack", "bag", "rucksack", "schoolbag", "knapsack"),
    "sofa": ("sofa", "couch", "settee"),
    "whiteboard": ("whiteboard", "board", "white board", "blackboard"),
    "fire_extinguisher": ("fire extinguisher", "extinguisher", "fire safety extinguisher"),
    "printer": ("printer", "laser printer", "inkjet printer", "desktop printer"),
    "copier": ("copier", "photocopier", "copy machine", "photocopy machine", "xerox",
               "multifunction printer"),
    "monitor": ("monitor", "computer monitor", "computer screen", "screen", "display",
                "computer", "pc", "desktop computer"),
    "laptop": ("laptop", "laptop computer", "notebook computer", "macbook"),
    "tv": ("tv", "television", "tv set", "telly", "tv screen", "flat screen", "television set"),
    "lamp": ("lamp", "floor lamp", "standing lamp", "standard lamp", "lamp stand"),
    "desk_lamp": ("desk lamp", "table lamp", "reading lamp", "anglepoise lamp"),
    "clock": ("clock", "wall clock"),
    "sign": ("sign", "signpost", "sign post", "signboard", "sign board", "floor sign",
             "information sign", "direction sign", "standing sign"),
    "wall_sign": ("wall sign", "exit sign", "door sign", "room sign", "emergency exit sign",
                  "plaque", "nameplate", "name plate"),
    "wet_floor_sign": ("wet floor sign", "caution sign", "warning sign", "wet floor cone",
                       "slippery floor sign", "cleaning sign"),
    "notice_board": ("notice board", "noticeboard", "bulletin board", "pinboard", "pin board",
                     "cork board", "corkboard", "message board"),
    "radiator": ("radiator", "heater", "heating radiator", "wall heater"),
    "elevator": ("elevator", "lift", "elevator door", "lift door", "elevator doors",
                 "lift doors"),
    "water_dispenser": ("water dispenser", "water cooler", "water fountain", "drinking fountain",
                        "water station", "water machine"),
    "vending_machine": ("vending machine", "snack machine", "drinks machine", "drink machine",
                        "soda machine", "candy machine", "vending"),
    "coat_rack": ("coat rack", "coat stand", "coat hanger", "hat stand", "hat rack",
                  "clothes rack", "coat tree"),
    "umbrella_stand": ("umbrella stand", "umbrella holder", "umbrella rack", "umbrella bin",
                       "umbrella", "umbrellas"),
    "bench": ("bench", "park bench", "waiting bench", "wooden bench"),
    "bicycle": ("bicycle", "bike", "push bike", "pushbike"),
    "suitcase": ("suitcase", "luggage", "trolley case", "travel case", "roller case",
                 "rolling suitcase", "travel bag"),
    "cactus": ("cactus", "cacti", "succulent"),
    "tall_plant": ("tall plant", "fern", "ficus", "palm", "palm plant", "rubber plant",
                   "floor plant", "dracaena", "yucca"),
    "potted_tree": ("potted tree", "tree", "indoor tree", "small tree", "tree in a pot",
                    "tree in a planter"),
    "fridge": ("fridge", "refrigerator", "freezer", "fridge freezer", "icebox"),
    "microwave": ("microwave", "microwave oven"),
    "oven": ("oven", "stove", "cooker", "hob", "cooktop", "kitchen stove", "range cooker"),
    "sink": ("sink", "washbasin", "wash basin", "basin", "hand basin", "kitchen sink"),
    "toilet": ("toilet", "wc", "loo", "lavatory", "toilet bowl"),
    "bed": ("bed", "single bed", "double bed"),
    "piano": ("piano", "upright piano"),
    "desk": ("desk", "office desk", "writing desk", "computer desk", "work desk", "study desk"),
}

#: A kind whose word people also say for things of a broader kind: "the desk that has a
#: flower pot on it" for a table, and in a building with tables and no desks "the desk" is the
#: office's table. The rule brain's matcher takes the broader kind for such a word where none
#: of the kind itself fits: a target no desk fits, a landmark while no desk is remembered.
SAID_FOR_BROADER: dict[str, str] = {"desk": "table"}

#: Irregular plurals (regular ones get "s"/"es" automatically).
_IRREGULAR_PLURALS: dict[str, str] = {
    "man": "men", "woman": "women", "person": "persons", "shelf": "shelves",
    "bookshelf": "bookshelves", "book shelf": "book shelves", "cactus": "cacti",
}

#: Words that name one particular object: phrase -> (category, name the scene gives it).
NAMES: dict[str, tuple[str, str]] = {
    "main door": ("door", "main door"),
    "main entrance": ("door", "main door"),
    "main exit": ("door", "main door"),
    # the front door of a building is its main door
    "front door": ("door", "main door"),
}

#: Colour words -> colour keys (:data:`COLOURS`).
COLOUR_WORDS: dict[str, str] = {
    "white": "white", "light grey": "light_grey", "light gray": "light_grey",
    "grey": "grey", "gray": "grey", "silver": "metal",
    "dark grey": "dark_grey", "dark gray": "dark_grey", "charcoal": "dark_grey",
    "black": "black", "red": "red", "crimson": "red", "scarlet": "red",
    "orange": "orange", "yellow": "yellow", "green": "green", "light green": "green",
    "dark green": "dark_green", "blue": "blue", "dark blue": "blue", "navy": "blue",
    "navy blue": "blue", "light blue": "light_blue", "sky blue": "light_blue",
    "cyan": "light_blue", "purple": "purple", "violet": "purple", "pink": "pink",
    "brown": "brown", "wood": "wood", "wooden": "wood", "beige": "beige", "tan": "beige",
    "cardboard": "cardboard", "terracotta": "terracotta", "metal": "metal",
    "metallic": "metal", "steel": "metal", "glass": "glass",
}

#: Human words for each category (what a prompt or a log line calls it).
_DESCRIPTIONS: dict[str, str] = {
    "chair_row": "row of chairs",
    "trash_can": "trash can",
    "plant": "pot of green plants",
    "intersection": "intersection",
    "fire_extinguisher": "fire extinguisher",
    "tv": "TV",
}

_TOKEN = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")
# "steps" names a staircase only as "the steps" / "flight of steps", never as a count of paces
_STEP_OK_BEFORE = frozenset({"the", "of", "those"})
_MOTION_AFTER = frozenset({"forward", "forwards", "ahead", "back", "backward", "backwards",
                           "left", "right", "straight", "to"})


def _plurals(phrase: str) -> list[str]:
    """Plural forms of a phrase (the last word is pluralised)."""
    if phrase in _IRREGULAR_PLURALS:
        return [_IRREGULAR_PLURALS[phrase]]
    head, _, last = phrase.rpartition(" ")
    if last.endswith(("s", "x", "ch", "sh")):
        forms = [last + "es"]
    elif last.endswith("y") and last[-2:-1] not in "aeiou":
        forms = [last[:-1] + "ies"]
    else:
        forms = [last + "s"]
    return [f"{head} {f}" if head else f for f in forms]


def _build_phrases() -> dict[str, str]:
    phrases: dict[str, str] = {}
    for category, words in CATEGORY_SYNONYMS.items():
        phrases[category.replace("_", " ")] = category
        for word in words:
            phrases.setdefault(word, category)
            # phrases that already contain a plural ("row of chairs") are not pluralised again
            if " of " not in word and " in " not in word and not word.endswith("s"):
                for plural in _plurals(word):
                    phrases.setdefault(plural, category)
    return phrases


#: Every phrase (singular and plural) -> canonical category.
PHRASES: dict[str, str] = _build_phrases()
_MAX_WORDS = max(len(p.split()) for p in (*PHRASES, *NAMES, *COLOUR_WORDS))


@dataclass(frozen=True, slots=True)
class Mention:
    """A category (or named object) found in a text, with its character span."""

    start: int
    end: int
    category: str
    name: str | None
    phrase: str  # the words as matched, lower case


def _tokens(text: str) -> list[tuple[int, int, str]]:
    """(start, end, word) for each word, possessive "'s" dropped from the word."""
    out = []
    for m in _TOKEN.finditer(text.lower()):
        word = m.group()
        if word.endswith("'s"):
            word = word[:-2]
        out.append((m.start(), m.end(), word))
    return out


def find_mentions(text: str) -> list[Mention]:
    """Every category or named object in ``text``, left to right, longest phrase first.

    Spans index into ``text``. "steps" counts as a staircase only as "the steps" and not when
    a direction follows ("the steps forward"), so "follow these steps" and "two steps" are not
    staircases.
    """
    toks = _tokens(text)
    words = [t[2] for t in toks]
    found: list[Mention] = []
    i = 0
    while i < len(toks):
        hit: Mention | None = None
        if i and f"{words[i - 1]} {words[i]}" in COLOUR_WORDS and words[i] in COLOUR_WORDS:
            # the second word of a colour ("dark green") starts no phrase ("green plant"):
            # "the dark green plant" is a dark green plant, not a "dark" green plant
            i += 1
            continue
        for n in range(min(_MAX_WORDS, len(toks) - i), 0, -1):
            phrase = " ".join(words[i:i + n])
            if phrase in NAMES:
                category, name = NAMES[phrase]
            elif phrase in PHRASES:
                category, name = PHRASES[phrase], None
            else:
                continue
            if phrase == "steps":
                before = words[i - 1] if i else ""
                after = words[i + n] if i + n < len(words) else ""
                if before not in _STEP_OK_BEFORE or after in _MOTION_AFTER:
                    continue
            hit = Mention(toks[i][0], toks[i + n - 1][1], category, name, phrase)
            i += n
            break
        if hit is None:
            i += 1
        else:
            found.append(hit)
    return found


# words after which a second mention describes the first ("table with a flowerpot")
_QUALIFIERS = frozenset({"with", "where", "that", "which", "on", "near", "next", "beside",
                         "by", "under", "behind", "at", "holding", "containing", "having",
                         "against", "in", "from", "of"})


def category_of(phrase: str) -> str | None:
    """The canonical category a phrase names, or None.

    Longest match wins ("row of chairs" is a chair row, not a chair); a canonical name is its
    own category; with several nouns the head noun wins: "office chair" is a chair, "table with
    a flowerpot" is a table, "plant pot" is a flowerpot.
    """
    text = phrase.strip().lower().replace("_", " ").replace("-", " ")
    if not text:
        return None
    if text in NAMES:
        return NAMES[text][0]
    if text in PHRASES:
        return PHRASES[text]
    mentions = find_mentions(text)
    if not mentions:
        return None
    # drop mentions that only qualify an earlier one
    head = [mentions[0]]
    for m in mentions[1:]:
        gap = set(_TOKEN.findall(text[head[-1].end:m.start]))
        if gap & _QUALIFIERS:
            break
        head.append(m)
    # in a compound noun ("chair cabinet") the last noun is the head
    return head[-1].category


def colour_of(word: str) -> str | None:
    """The colour key a colour word names ("gray" -> "grey", "wooden" -> "wood").

    A longer text is searched for its first colour phrase ("a light blue bin" -> light_blue).
    """
    text = " ".join(_TOKEN.findall(word.strip().lower().replace("_", " ").replace("-", " ")))
    if text in COLOUR_WORDS:
        return COLOUR_WORDS[text]
    words = text.split()
    for i in range(len(words)):
        for n in (2, 1):  # "light blue" before "blue"
            key = " ".join(words[i:i + n])
            if i + n <= len(words) and key in COLOUR_WORDS:
                return COLOUR_WORDS[key]
    return None


def matches_category(perceived: str, wanted: str) -> bool:
    """Whether a perceived category or free-text label counts as a ``wanted`` category.

    Both sides go through the synonyms, so "blue plastic bin" matches "trash_can" and
    "office chair" matches "chair"; a kind counts as its parent the way the simulator's
    ontology says (a chair row is a chair, a flowerpot is a plant).
    """
    have = category_of(perceived)
    want = category_of(wanted)
    if have is None or want is None:
        return False
    if have == want:
        return True
    return answers_to(have, want)


def answers_to(kind: str, wanted: str) -> bool:
    """Whether an object of canonical ``kind`` counts as a ``wanted`` kind."""
    known = KINDS.get(kind)
    return wanted == kind or (known is not None and wanted in known.kind_of)


def describe_category(category: str) -> str:
    """Human words for a category: "trash_can" -> "trash can", "chair_row" -> "row of chairs"."""
    return _DESCRIPTIONS.get(category, category.replace("_", " "))


#: The canonical categories, in the ontology's order.
CATEGORY_NAMES: tuple[str, ...] = tuple(KINDS)

__all__ = [
    "CATEGORY_NAMES",
    "CATEGORY_SYNONYMS",
    "COLOURS",
    "COLOUR_WORDS",
    "KINDS",
    "NAMES",
    "PHRASES",
    "SAID_FOR_BROADER",
    "Mention",
    "ObjectKind",
    "answers_to",
    "category_of",
    "colour_of",
    "describe_category",
    "find_mentions",
    "matches_category",
]
