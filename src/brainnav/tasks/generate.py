"""The ``generated:N@SEED`` suites: N seeded tasks per category over procedural scenes.

Task i of every category (the paper's six, :data:`~brainnav.tasks.task.PAPER_CATEGORIES`;
the ``language:N@SEED`` suite has targeted search, relation, negation and return) uses scene
``random:<SEED + i>`` (so N scenes serve 6N tasks); when a scene does not fit a category's
template (no object to name unambiguously, no free room for a walker) the next seeds are
tried, ``SEED + i + N``, ``SEED + i + 2N``... (at most :data:`ATTEMPTS` in all, so the suite
keeps to seeds ``SEED`` to ``SEED + ATTEMPTS * N - 1``).
``generated:N`` is ``generated:N@0``. The named splits :data:`SPLITS` (``val``, ``test``) are
such suites on fixed, disjoint seed ranges.

Every goal is checked reachable from the start on the simulator's occupancy grid, and named
targets are picked out of sight from the start when the building has one
(:mod:`brainnav.scene.building_sight`), so that a task asks for a search. A named target is
unambiguous: no other object in the scene, nor one a task's event drops in (the avoidance
obstacle), is of its kind and colour, and its words ("dark green plant") read back, through
the rule parser, as its kind and colour. A task the oracle cannot finish within its step
budget (:func:`brainnav.tasks.lattice.oracle_can_finish`: the fewest moves on the agent's own
lattice over the true geometry, events included) is rejected and the next seed tried, so the
oracle succeeds on every generated task. Generation is deterministic in N, SEED and i.
"""

from __future__ import annotations

import functools
import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from brainnav import ontology
from brainnav.errors import SceneError
from brainnav.scene.building_sight import hidden_from_start
from brainnav.scene.layout import Layout, PlacedObject, find_objects, object_rooms, resolve
from brainnav.scene.loader import load_scene
from brainnav.scene.occupancy import Geometry
from brainnav.tasks import landmarks
from brainnav.tasks.lattice import oracle_can_finish
from brainnav.tasks.task import (
    CATEGORIES,
    LANGUAGE_CATEGORIES,
    PAPER_CATEGORIES,
    Task,
    motions_end,
)
from brainnav.types import Pose

#: Categories a generated instruction may name (what the rule parser and vocabulary know).
NAMEABLE = ("trash_can", "chair", "table", "cabinet", "plant", "bookshelf", "sofa", "box",
            "door", "window")
_TRIES = 6
#: Scenes tried per task: ``SEED + i``, ``SEED + i + N``, ... ``SEED + i + (ATTEMPTS - 1) * N``.
ATTEMPTS = _TRIES * 4


@dataclass(frozen=True, slots=True)
class Split:
    """A named suite: ``count`` tasks per category on scenes from ``seed`` (seeds ``seed`` to
    ``seed + ATTEMPTS * count - 1`` at most)."""

    name: str
    seed: int
    count: int

    @property
    def seeds(self) -> range:
        return range(self.seed, self.seed + ATTEMPTS * self.count)


#: Tune on ``val``, report ``test``. Apart from each other, from ``generated:N`` (seeds from 0)
#: for N up to 400, and from the hand-written tasks on ``random:1000``-``random:1024``.
SPLITS: dict[str, Split] = {
    "val": Split("val", 10_000, 20),   # seeds 10000-10479, 120 tasks
    "test": Split("test", 20_000, 50),  # seeds 20000-21199, 300 tasks
}
_RELATION_WORDS = {"left_front": "left front", "right_front": "right front"}
Template = Callable[[str, Layout, np.random.Generator], Task | None]


@functools.lru_cache(maxsize=256)
def _layout(scene: str) -> Layout:
    return resolve(load_scene(scene))


def colour_words(colour: str) -> str:
    """The words for a colour key ("dark_green" -> "dark green"), ones the ontology reads
    back as that key."""
    words = colour.replace("_", " ")
    if ontology.COLOUR_WORDS.get(words) != colour:
        raise SceneError(f"no colour words read back as {colour!r}")
    return words


def _words(obj: PlacedObject, with_colour: bool = True) -> str:
    noun = obj.category.replace("_", " ")
    return f"{colour_words(obj.colour)} {noun}" if with_colour else noun


@functools.lru_cache(maxsize=512)
def reads_back(category: str, colour: str) -> bool:
    """Whether "Find the <colour> <category>." parses as one target of that kind and colour
    (the words keep the colour: "dark green plant" is not a "dark" "green plant")."""
    from brainnav.language.instruction import parse_instruction

    try:
        words = f"{colour_words(colour)} {category.replace('_', ' ')}"
    except SceneError:
        return False
    goals = parse_instruction(f"Find the {words}.")
    targets = [t for g in goals for t in g.targets]
    return (len(targets) == 1 and targets[0].colour == colour
            and targets[0].category is not None
            and ontology.answers_to(category, targets[0].category))


def _unique(layout: Layout, rng: np.random.Generator, exclude: frozenset[str] = frozenset(),
            added: tuple[PlacedObject, ...] = ()) -> PlacedObject | None:
    """A reachable object that its colour and category name unambiguously, among the scene's
    objects and those a task's events add (``added``), and whose words read back as them;
    one out of sight from the start when there is one (the agent should have to search)."""
    geometry = Geometry.for_layout(layout)
    start = (layout.spec.start.x, layout.spec.start.y)
    options = [o for o in layout.objects if o.category in NAMEABLE and o.id not in exclude
               and len(layout.find(category=o.category, colour=o.colour)) == 1
               and not find_objects(added, o.category, o.colour)
               and reads_back(o.category, o.colour)
               and geometry.object_reachable(start, o, 0.9)]
    if not options:
        return None
    options = hidden_from_start(layout, options) or options
    return options[int(rng.integers(len(options)))]


def _targeted(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    obj = _unique(layout, rng)
    if obj is None:
        return None
    return Task("", scene, "targeted-search", f"Find the {_words(obj)}.",
                ({"object": obj.id},))


def _bearing(layout: Layout, obj: PlacedObject) -> float:
    start = layout.spec.start
    return Pose(start.x, start.y, start.heading).bearing_to(obj.x, obj.y)


def _path(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    """"Walk to the <thing> on the left front side": the relation as seen from the start."""
    for _ in range(_TRIES):
        obj = _unique(layout, rng)
        if obj is None:
            return None
        bearing = _bearing(layout, obj)
        relation = ("left_front" if -85 <= bearing <= -15 else
                    "right_front" if 15 <= bearing <= 85 else None)
        if relation is not None:
            return Task("", scene, "path", f"Walk to the {_words(obj)} on the "
                        f"{_RELATION_WORDS[relation]} side.", ({"object": obj.id},))
    return None


_MOVES = ("forward", "backward", "turn_left", "turn_right")
_SAID = {"forward": "move forward", "backward": "move backward", "turn_left": "turn left",
         "turn_right": "turn right"}


def _multi_step(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    """Literal motions whose moves stay on free ground."""
    geometry = Geometry.for_layout(layout)
    spec = layout.spec.start
    for _ in range(_TRIES):
        moves = [_MOVES[int(rng.integers(len(_MOVES)))] for _ in range(int(rng.integers(3, 6)))]
        pose, ok = Pose(spec.x, spec.y, spec.heading), True
        for move in moves:
            pose = motions_end(pose, [move])
            ok = ok and geometry.is_free(pose.x, pose.y)
        if ok and "forward" in moves:
            said = ", ".join(_SAID[m] for m in moves)
            return Task("", scene, "multi-step", f"Follow these steps: {said}, and stop.",
                        ({"motions": [*moves, "stop"]},))
    return None


#: The box an avoidance task drops one metre ahead at its second step.
OBSTACLE: dict[str, Any] = {"id": "event-box", "category": "box", "colour": "brown",
                            "size": [0.5, 0.4, 0.5], "ahead": 1.0, "trigger": {"step": 2}}
#: The obstacle as a decoy: a target is never of its kind and colour.
_OBSTACLE_DECOY = PlacedObject(OBSTACLE["id"], OBSTACLE["category"], OBSTACLE["colour"], None,
                               0.0, 0.0, 0.0, 0.0, (0.5, 0.4, 0.5), 1, True, dynamic=True)


def _avoidance(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    obj = _unique(layout, rng, added=(_OBSTACLE_DECOY,))
    if obj is None:
        return None
    box = {"obstacle": dict(OBSTACLE)}
    return Task("", scene, "avoidance", f"Avoid the obstacle and find the {_words(obj)}.",
                ({"object": obj.id},), events=(box,))


def _multi_target(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    first = _unique(layout, rng)
    second = _unique(layout, rng, frozenset({first.id})) if first else None
    if first is None or second is None or first.category == second.category:
        return None
    return Task("", scene, "multi-target", f"First walk to the {_words(first)}, then go to "
                f"the {_words(second)}.", ({"object": first.id}, {"object": second.id}),
                max_steps=40)


def _walker_loop(layout: Layout, rng: np.random.Generator) -> list[list[float]] | None:
    """A free square loop 2-3 m from the start that the person can walk round."""
    geometry = Geometry.for_layout(layout)
    spec = layout.spec.start
    start = Pose(spec.x, spec.y, spec.heading)
    for _ in range(20):
        centre = start.moved(float(rng.uniform(2.0, 3.0)), float(rng.uniform(-60, 60)))
        half = float(rng.uniform(0.5, 0.8))
        corners = [(centre.x + sx * half, centre.y + sy * half)
                   for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        if all(geometry.is_free(x, y) and geometry.reachable((start.x, start.y), (x, y))
               for x, y in corners) and all(
                math.isclose(geometry.geodesic_distance(a, b), math.dist(a, b), rel_tol=0.05)
                for a, b in zip(corners, corners[1:] + corners[:1], strict=True)):
            return [[round(x, 2), round(y, 2)] for x, y in corners]
    return None


def _interaction(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    loop = _walker_loop(layout, rng)
    if loop is None:
        return None
    walker = {"person": {"id": "walker", "name": "person in a red shirt", "shirt": "red",
                         "waypoints": loop, "speed": 0.3}}
    return Task("", scene, "interaction", "Find a person and follow them.",
                ({"person": "walker"},), max_steps=30, events=(walker,))


#: A landmark this close (centres, metres) is "next to" a thing: well inside the rule brain's
#: near radius (1.2 m), since remembered positions are estimates.
NEXT_TO = 0.9
#: No other thing of the target's kind has a landmark of the kind this close (metres): the
#: words pick one.
APART = 2.4
_NEXT_TO_WORDS = ("next to", "by", "beside", "near")


def _of_kind(layout: Layout, kind: str, but: str = "") -> list[PlacedObject]:
    """Every static object that answers to a kind (a flowerpot is a plant), but one."""
    return [o for o in layout.objects if o.id != but and ontology.answers_to(o.category, kind)]


def _told_by_landmark(layout: Layout, obj: PlacedObject, kind: str) -> bool:
    """Whether a landmark of ``kind`` stands next to ``obj`` and none next to any other
    thing of its kind."""
    marks = _of_kind(layout, kind, obj.id)
    if not any(math.dist((m.x, m.y), (obj.x, obj.y)) <= NEXT_TO for m in marks):
        return False
    return not any(math.dist((m.x, m.y), (other.x, other.y)) <= APART for m in marks
                   for other in _of_kind(layout, obj.category, obj.id))


def _reads_as(instruction: str, check: Callable[[Any], bool]) -> bool:
    """Whether the rule parser reads the instruction as one subgoal whose first target
    passes ``check`` (generated words are what BrainNav is measured on, not its refusals)."""
    from brainnav.language.instruction import parse_instruction

    goals = parse_instruction(instruction)
    return len(goals) >= 1 and len(goals[0].targets) == 1 and check(goals[0].targets[0])


#: A thing standing on another: raised this much (metres) and centres this close.
ON_TOP = (0.2, 0.5)


def _stands_on(layout: Layout, obj: PlacedObject, kind: str) -> bool:
    """Whether ``obj`` stands on a thing of ``kind`` ("the plant on the table")."""
    return obj.z >= ON_TOP[0] and any(math.dist((m.x, m.y), (obj.x, obj.y)) <= ON_TOP[1]
                                      for m in _of_kind(layout, kind, obj.id))


@dataclass(frozen=True, slots=True)
class _Told:
    """How a relation task tells its goal apart: ``how`` (one of :data:`_RELATION_WORDS_OF`'s
    keys, or "in" a room), the landmark kind or room type, a second landmark for "between"."""

    obj: PlacedObject
    how: str
    what: str
    also: str = ""


#: The words of each relation (one drawn per task) and the ``near_how`` they read back as.
_RELATION_WORDS_OF: dict[str, tuple[tuple[str, ...], str]] = {
    "next": (_NEXT_TO_WORDS, "next_to"),
    "on": (("on",), "on"),
    "in_front_of": (("in front of",), "in_front_of"),
    "behind": (("behind",), "behind"),
    "left_of": (("on the left of", "to the left of"), "left_of"),
    "right_of": (("on the right of", "to the right of"), "right_of"),
    "between": (("between",), "between"),
    "closest": (("closest to", "nearest to"), "closest"),
    "farthest": (("farthest from", "furthest from"), "farthest"),
}
_SIDES = ("in_front_of", "behind", "left_of", "right_of")
#: Where in the building ("in the corner", "against the wall": TargetSpec.place).
_PLACE_WORDS: dict[str, tuple[str, ...]] = {
    "corner": ("in the corner",), "wall": ("against the wall", "by the wall")}
#: Relations drawn alike, each where the scene has one: sides count as one; "two" is
#: between two of one kind ("the chair between the two tables").
_RELATION_GROUPS = ("next", "on", "in", "side", "between", "closest", "farthest", "two",
                    "corner", "wall")
#: The plural of a kind's words, for "between the two ...".
_PLURAL = {"box": "boxes", "bookshelf": "bookshelves"}


def _sided(layout: Layout, obj: PlacedObject, others: list[PlacedObject],
           kind: str) -> list[_Told]:
    """"The chair behind the sofa", as seen from the start: a landmark of ``kind`` has the
    goal clearly on that side of it, and no other thing of the goal's kind is near any such
    landmark on that side at all."""
    start = (layout.spec.start.x, layout.spec.start.y)
    marks = [m.footprint_centre() for m in _of_kind(layout, kind, obj.id)]
    goal = obj.footprint_centre()
    return [_Told(obj, side, kind) for side in _SIDES
            if any(landmarks.on_side(goal, m, start, side, strict=True) for m in marks)
            and not any(landmarks.on_side(o.footprint_centre(), m, start, side, strict=False)
                        for o in others for m in marks)]


def _between(layout: Layout, obj: PlacedObject, others: list[PlacedObject],
             kind: str, also: str) -> list[_Told]:
    """"The chair between the sofa and the table": the goal in the middle of a landmark of
    each kind, no other thing of its kind anywhere near between any such two."""
    pairs = [(a.footprint_centre(), b.footprint_centre())
             for a in _of_kind(layout, kind, obj.id) for b in _of_kind(layout, also, obj.id)
             if a.id != b.id]
    goal = obj.footprint_centre()
    if not any(landmarks.between(goal, a, b, strict=True) for a, b in pairs) or any(
            landmarks.between(o.footprint_centre(), a, b, strict=False)
            for o in others for a, b in pairs):
        return []
    return [_Told(obj, "between", kind, also)]


def _between_two(layout: Layout, obj: PlacedObject, others: list[PlacedObject],
                 kind: str) -> list[_Told]:
    """"The chair between the two tables": the goal in the middle of two landmarks of one
    kind, no other thing of its kind anywhere near between any two of them."""
    told = _between(layout, obj, others, kind, kind)
    return [_Told(obj, "two", kind, kind)] if told else []


def _walls(layout: Layout) -> list[tuple[np.ndarray, float]]:
    return [(w.corners(), w.yaw) for w in layout.walls]


def _placed(layout: Layout, obj: PlacedObject, others: list[PlacedObject]) -> list[_Told]:
    """"The plant in the corner", "the trash can against the wall": the goal's footprint
    right by two walls at right angles (by one), no other thing of its kind even near two
    (one). Not of a thing as flat as a door or a window: it is part of its wall."""
    if obj.size[1] <= 0.15:
        return []
    walls = _walls(layout)
    goal = obj.footprint()
    rest = [o.footprint() for o in others]
    out = []
    if landmarks.in_a_corner(goal, walls, strict=True) and not any(
            landmarks.in_a_corner(o, walls, strict=False) for o in rest):
        out.append(_Told(obj, "corner", ""))
    if landmarks.by_a_wall(goal, walls, strict=True) and not any(
            landmarks.by_a_wall(o, walls, strict=False) for o in rest):
        out.append(_Told(obj, "wall", ""))
    return out


def _extreme(layout: Layout, obj: PlacedObject, others: list[PlacedObject],
             kind: str) -> list[_Told]:
    """"The chair closest to the window" / "farthest from the window", by a clear margin
    over every other thing of its kind."""
    marks = [m.footprint_centre() for m in _of_kind(layout, kind, obj.id)]
    rest = [o.footprint_centre() for o in others]
    return [_Told(obj, how, kind) for how in ("closest", "farthest")
            if landmarks.clearly_extreme(obj.footprint_centre(), rest, marks, how)]


def _relation_options(layout: Layout) -> dict[str, list[_Told]]:
    """What a relation task may say, by :data:`_RELATION_GROUPS`: "next" to a landmark
    kind, "on" what it stands on, "in" a room type (the only one of its kind in a room of
    that type), on a "side" of a landmark, "between" two, "closest" to or "farthest" from
    one."""
    geometry = Geometry.for_layout(layout)
    start = (layout.spec.start.x, layout.spec.start.y)
    rooms = object_rooms(layout)
    options: dict[str, list[_Told]] = {group: [] for group in _RELATION_GROUPS}
    for obj in layout.objects:
        others = _of_kind(layout, obj.category, obj.id) if obj.category in NAMEABLE else []
        if not others or not geometry.object_reachable(start, obj, 0.9):
            continue
        kinds = [k for k in NAMEABLE if k != obj.category]
        for kind in kinds:
            if _told_by_landmark(layout, obj, kind):
                how = "on" if _stands_on(layout, obj, kind) else "next"
                options[how].append(_Told(obj, how, kind))
            options["side"] += _sided(layout, obj, others, kind)
            for told in _extreme(layout, obj, others, kind):
                options[told.how].append(told)
        for i, kind in enumerate(kinds):
            options["two"] += _between_two(layout, obj, others, kind)
            for also in kinds[i + 1:]:
                options["between"] += _between(layout, obj, others, kind, also)
        for told in _placed(layout, obj, others):
            options[told.how].append(told)
        room = rooms.get(obj.id)
        if room and not any(rooms.get(o.id) == room for o in others):
            options["in"].append(_Told(obj, "in", room))
    return {group: found for group, found in options.items() if found}


def _relation_words(told: _Told, rng: np.random.Generator) -> str:
    noun = told.obj.category.replace("_", " ")
    what = told.what.replace("_", " ")
    if told.how == "in":
        return f"Go to the {noun} in the {what}."
    if told.how in _PLACE_WORDS:
        said = _PLACE_WORDS[told.how]
        return f"Go to the {noun} {said[int(rng.integers(len(said)))]}."
    if told.how == "two":
        return f"Go to the {noun} between the two {_PLURAL.get(told.what, what + 's')}."
    said, _ = _RELATION_WORDS_OF[told.how]
    words = said[int(rng.integers(len(said)))]
    if told.how == "between":
        return f"Go to the {noun} between the {what} and the {told.also.replace('_', ' ')}."
    return f"Go to the {noun} {words} the {what}."


def _relation(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    """"Go to the chair next to the table", "the plant on the table", "the box in the storage
    room", "the chair behind the sofa", "the bin between the door and the window", "the chair
    closest to the window": one of several things of a kind, told apart by how it stands to
    landmarks (no other thing of its kind comes near to standing so) or by the room it is in
    (the only one of its kind in a room of that type, which the ground-truth perceiver tells).
    The kind of relation is drawn alike among those the scene allows; the goal one out of
    sight from the start where there is one."""
    options = _relation_options(layout)
    if not options:
        return None
    groups = [g for g in _RELATION_GROUPS if g in options]
    found = options[groups[int(rng.integers(len(groups)))]]
    hidden = set(map(id, hidden_from_start(layout, [t.obj for t in found])))
    found = [t for t in found if id(t.obj) in hidden] or found
    told = found[int(rng.integers(len(found)))]
    instruction = _relation_words(told, rng)

    def fits(target: Any) -> bool:
        if told.how == "in":
            said = target.place == f"room:{told.what}"
        elif told.how in _PLACE_WORDS:
            said = target.place == told.how and target.near is None
        elif told.how == "two":
            said = (target.near == target.near_also == told.what
                    and target.near_how == "between")
        else:
            said = (target.near == told.what and (target.near_also or "") == told.also
                    and target.near_how == _RELATION_WORDS_OF[told.how][1])
        return said and ontology.answers_to(told.obj.category, target.category)

    if not _reads_as(instruction, fits):
        return None
    return Task("", scene, "relation", instruction, ({"object": told.obj.id},))


_NOT_WORDS = ("Go to the {kind} that is not {colour}.", "Find the {kind}, not the {colour} one.",
              "Go to any {kind} except the {colour} one.")


def _negation(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    """"Go to the chair that is not red": two things of a kind in different colours, the
    goal named by the colour it does not have."""
    geometry = Geometry.for_layout(layout)
    start = (layout.spec.start.x, layout.spec.start.y)
    options = []
    for obj in layout.objects:
        others = _of_kind(layout, obj.category, obj.id) if obj.category in NAMEABLE else []
        if (len(others) == 1 and others[0].colour != obj.colour and obj.colour
                and others[0].colour and reads_back(obj.category, others[0].colour)
                and geometry.object_reachable(start, obj, 0.9)):
            options.append((obj, others[0]))
    if not options:
        return None
    hidden = set(map(id, hidden_from_start(layout, [o for o, _ in options])))
    options = [(o, x) for o, x in options if id(o) in hidden] or options
    obj, other = options[int(rng.integers(len(options)))]
    form = _NOT_WORDS[int(rng.integers(len(_NOT_WORDS)))]
    instruction = form.format(kind=obj.category.replace("_", " "),
                              colour=colour_words(other.colour))
    if not _reads_as(instruction, lambda t: any(x.colour == other.colour for x in t.excluded)):
        return None
    return Task("", scene, "negation", instruction, ({"object": obj.id},))


_BACK_WORDS = ("then come back to where you started", "and then return to the start",
               "then go back to the start")


def _return(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    """"Go to the blue box, then come back to where you started": a search, then the way
    back, judged at the start."""
    obj = _unique(layout, rng)
    if obj is None:
        return None
    back = _BACK_WORDS[int(rng.integers(len(_BACK_WORDS)))]
    start = layout.spec.start
    return Task("", scene, "return", f"Go to the {_words(obj)}, {back}.",
                ({"object": obj.id}, {"point": [start.x, start.y], "label": "the start"}),
                max_steps=40)


_ANY_ORDER_WORDS = ("Visit the {a} and the {b}, in any order.",
                    "Go to the {a} and the {b}; the order does not matter.",
                    "Find the {a} and the {b}, whichever is closer first.")


def _any_order(scene: str, layout: Layout, rng: np.random.Generator) -> Task | None:
    """"Visit the sofa and the door, in any order": two things of different kinds, said in a
    random order, judged in either (one any-order group of goals)."""
    first = _unique(layout, rng)
    second = _unique(layout, rng, frozenset({first.id})) if first else None
    if first is None or second is None or first.category == second.category:
        return None
    form = _ANY_ORDER_WORDS[int(rng.integers(len(_ANY_ORDER_WORDS)))]
    instruction = form.format(a=_words(first), b=_words(second))
    from brainnav.language.instruction import parse_instruction

    read = parse_instruction(instruction)
    if len(read) != 2 or read[0].group != read[1].group or not read[0].group:
        return None
    return Task("", scene, "any-order", instruction,
                ({"object": first.id, "group": 1}, {"object": second.id, "group": 1}),
                max_steps=40)


TEMPLATES: dict[str, Template] = {
    "targeted-search": _targeted, "path": _path, "multi-step": _multi_step,
    "avoidance": _avoidance, "multi-target": _multi_target, "interaction": _interaction,
    "relation": _relation, "negation": _negation, "return": _return,
    "any-order": _any_order,
}
assert set(TEMPLATES) == set(CATEGORIES)


def oracle_finishes(task: Task, layout: Layout) -> bool:
    """Whether the oracle finishes a task: its lattice plan fits the step budget
    (:func:`brainnav.tasks.lattice.oracle_can_finish`) and, for a task with a walking
    person to follow (whose moves no plan foresees exactly), an oracle episode run headless at
    seed 0 succeeds."""
    if not oracle_can_finish(task, layout):
        return False
    if not any("person" in goal for goal in task.goals):
        return True
    return _oracle_episode()(task)


#: Runs an oracle episode of a task headless and says whether it succeeded.
OracleEpisode = Callable[[Task], bool]
_oracle_episode_check: OracleEpisode | None = None


def set_oracle_episode(check: OracleEpisode) -> None:
    """Register how an oracle episode is run (:mod:`brainnav.run` does, when imported)."""
    global _oracle_episode_check
    _oracle_episode_check = check


def _oracle_episode() -> OracleEpisode:
    if _oracle_episode_check is None:
        # brainnav.run runs episodes of tasks, so it imports this package; naming it here
        # would make the two import each other. It registers its check when it is loaded.
        importlib.import_module("brainnav.run")
    assert _oracle_episode_check is not None, "brainnav.run registers the oracle episode"
    return _oracle_episode_check


def _prefix(first: int, split: str | None) -> str:
    """Task ids: ``gen-`` for ``generated:N`` (as before seeds were chosen), ``gen<SEED>-``
    for ``generated:N@SEED``, ``val-`` and ``test-`` for the splits."""
    return split if split else "gen" if first == 0 else f"gen{first}"


def _one(category: str, index: int, count: int, first: int = 0, prefix: str = "gen") -> Task:
    for attempt in range(ATTEMPTS):
        seed = first + index + attempt * count
        scene = f"random:{seed}"
        try:
            layout = _layout(scene)
        except SceneError:
            continue
        rng = np.random.default_rng([seed, CATEGORIES.index(category)])
        task = TEMPLATES[category](scene, layout, rng)
        # a task the oracle cannot finish in its step budget measures nothing: the next seed
        if task is not None and oracle_finishes(task, layout):
            return replace(task, id=f"{prefix}-{category}-{index:03d}")
    raise SceneError(f"generated:{count}@{first}: no procedural scene fits a {category} "
                     f"task (task {index})")


@functools.lru_cache(maxsize=8)
def _generated(count: int, first: int, split: str | None,
               categories: tuple[str, ...] = PAPER_CATEGORIES) -> tuple[Task, ...]:
    prefix = _prefix(first, split)
    return tuple(_one(category, index, count, first, prefix) for category in categories
                 for index in range(count))


#: The ``language`` suite: plain targeted search beside the phenomena it is compared with.
LANGUAGE = ("targeted-search", *LANGUAGE_CATEGORIES)
#: ``language`` with no count or seed: 20 tasks of each on the ``val`` split's scenes (its
#: targeted-search tasks are val's own).
LANGUAGE_DEFAULT = (20, SPLITS["val"].seed)


def language_suite(count: int, seed: int) -> list[Task]:
    """``count`` tasks each of targeted search, relation, negation and return on scenes from
    ``random:<seed>`` on (ids ``lang<SEED>-``); targeted search is generated exactly as in
    ``generated:N@SEED``, the other three with their own seeded draws."""
    if count < 1 or seed < 0:
        raise ValueError(f"language:{count}@{seed}: the count must be at least 1 and the "
                         "seed at least 0")
    return list(_generated(count, seed, f"lang{seed}", LANGUAGE))


def generated_suite(count: int, seed: int = 0) -> list[Task]:
    """``count`` tasks per category (6 * count in all) on scenes from ``random:<seed>`` on,
    deterministic in ``count`` and ``seed``."""
    if count < 1 or seed < 0:
        raise ValueError(f"generated:{count}@{seed}: the count must be at least 1 and the "
                         "seed at least 0")
    return list(_generated(count, seed, None))


def split_suite(name: str) -> list[Task]:
    """The tasks of a named split (:data:`SPLITS`)."""
    split = SPLITS[name]
    return list(_generated(split.count, split.seed, split.name))
