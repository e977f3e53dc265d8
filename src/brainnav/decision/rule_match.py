"""Which remembered object a target description means, for the rule brain.

Exact category matches come first (colour and name must agree); only when none is remembered
does an object whose free-text label the grounder places in the target's kind count ("blue
recycling receptacle" for a trash can), and for a target known only by its words, the label
the grounder finds closest. Then the qualifiers pick one: a side or direction seen from where
the subgoal began ("the bin behind you"), a landmark within reach ("the chair next to the
window"), an order along the way ("the second door on the left": doors on the left, in the
order they come along the heading the subgoal began with) or an end ("the table at the far
end": the farthest from where the subgoal began). Otherwise the nearest.

A landmark relation (``near_how``: "next to", "under", "behind the sofa", "between the sofa
and the table", "the chair closest to the window") is judged on the remembered positions, as
seen from where the subgoal began; a candidate with no landmark of the kind near it is no goal
until one is seen. A place ("against the wall", "in the corner") is judged on the structure
around the candidate's footprint: the surfaces sight rays ended on that no perceived thing's
footprint explains, a straight run of them beside it (a wall) or two at right angles (a corner)
(:mod:`brainnav.decision.rule_places`); only the candidates that fit are goals, where the
perceiver tells footprints, and the ones that fit are preferred where it does not (then walls
and furniture look alike, and the matcher says so). "Under" and "on" are judged on footprints
and heights where the perceiver tells them, else on centres (said).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from brainnav.decision import rule_places
from brainnav.decision.base import DecisionContext
from brainnav.grounding import Grounder, ground_kind
from brainnav.mapping import MapState
from brainnav.memory import RememberedObject
from brainnav.ontology import (
    KINDS,
    SAID_FOR_BROADER,
    answers_to,
    category_of,
    colour_of,
    matches_category,
)
from brainnav.types import Pose, TargetSpec, heading_difference, heading_of, heading_vector

#: Bearing windows (degrees from the heading the subgoal began with) of the relation words.
RELATIONS = {"front": (-50, 50), "left_front": (-95, -5), "right_front": (5, 95),
             "left": (-150, -30), "right": (30, 150), "back": (130, 230)}
#: How far to a side of the way an object must stand to count as "on the left" (metres).
SIDE_OFFSET = 0.25
#: Stacked things ("the box on the table", "the bin under the desk"): centres this close (m).
STACKED = 0.8
#: "behind", "in front of", "left of", "between": the landmark within this many near radii
#: (such a thing stands a little farther off than one "next to" it).
SIDED_REACH = 1.5

Point = tuple[float, float]
#: The one headed for stays the goal while it is at most this much farther than the nearest
#: that fits (metres): a robot blocked on the way to one grey can switched to the other and
#: back, and ran out of steps between them (issue 24).
KEEP_SLACK = 2.0
#: A remembered object within this of where the one headed for was is the same thing (its
#: position moves as sightings from new places average in).
SAME_PLACE = 1.0


def exact_match(obj: RememberedObject, target: TargetSpec) -> bool:
    return (bool(target.category) and matches_category(obj.category, target.category)
            and (target.colour is None or obj.colour == target.colour)
            and (target.name is None or (obj.name is not None
                                         and target.name.lower() in obj.name.lower())))


class Matcher:
    """Grounds targets in memory; remembers what the grounder made of each label."""

    def __init__(self, grounder: Grounder | None, near_radius: float) -> None:
        self.grounder = grounder
        self.near_radius = near_radius
        self._kinds: dict[str, str | None] = {}
        #: approximations made in grounding, each said once (take_notes)
        self._notes: list[str] = []
        self._said: set[str] = set()

    def note(self, text: str) -> None:
        """Say an approximation once an episode: the rule brain warns of it and puts it in
        the step's thought."""
        if text not in self._said:
            self._said.add(text)
            self._notes.append(text)

    def take_notes(self) -> list[str]:
        """The approximations noted since the last call."""
        notes, self._notes = self._notes, []
        return notes

    def reset(self) -> None:
        self._notes, self._said = [], set()

    def kind_of_label(self, label: str) -> str | None:
        if label not in self._kinds:
            kind = category_of(label)
            if kind is None and self.grounder is not None:
                found = ground_kind(label, self.grounder)
                kind = found.kind if found else None
            self._kinds[label] = kind
        return self._kinds[label]

    def _by_words(self, objects: tuple[RememberedObject, ...],
                  target: TargetSpec) -> list[RememberedObject]:
        """Objects the grounder says the target means, by their labels."""
        if self.grounder is None:
            return []
        labelled = [o for o in objects if o.label]
        if not target.category:  # known only by its words: the closest label, if clear
            best = self.grounder.best(target.text, [o.label for o in labelled])
            return [labelled[best.index]] if best else []
        found = []
        for obj in labelled:
            if obj.category in KINDS:
                # its kind is known (the perceiver said it): a red "Fire exit" sign is no
                # red door, whatever its words (val-path-013 stopped by the sign)
                continue
            kind = self.kind_of_label(obj.label)
            colour = obj.colour or colour_of(obj.label)
            if (kind is not None and answers_to(kind, target.category)
                    and (target.colour is None or colour in (None, target.colour))):
                found.append(obj)
        return found

    def candidates(self, target: TargetSpec,
                   objects: tuple[RememberedObject, ...]) -> list[RememberedObject]:
        """Objects the description fits, before the qualifiers pick one."""
        return [o for o in objects if exact_match(o, target)] or self._by_words(objects, target)

    def landmarks(self, kind: str | None, objects: tuple[RememberedObject, ...]) -> list[Point]:
        """Where the remembered objects of a landmark's kind are (of the broader kind while
        none of it is remembered, as for candidates)."""
        for said in _said(kind):
            found = [o.position for o in objects if o.position is not None
                     and (matches_category(o.category, said)
                          or (o.label and self.kind_of_label(o.label) == said))]
            if found:
                return found
        return []

    def ground(self, target: TargetSpec, objects: tuple[RememberedObject, ...], here: Pose,
               origin: Pose, surfaces: Sequence[Point] = (),
               keep: RememberedObject | None = None) -> RememberedObject | None:
        """The remembered object the words refer to; None if not seen (or not enough seen:
        the second door needs two doors on that side). ``surfaces`` are where the map's sight
        rays ended (MapState.surface_points), for walls and corners. Of several
        that fit, ``keep`` (the one headed for so far) while it still fits and is not much
        farther than the nearest. "The desk with the flowerpot on it": a desk that fits the
        words, else a table that does (ontology.SAID_FOR_BROADER: people call a table so)."""
        found = self._ground(target, objects, here, origin, surfaces, keep)
        broader = SAID_FOR_BROADER.get(target.category or "")
        if found is None and broader:
            found = self._ground(replace(target, category=broader), objects, here, origin,
                                 surfaces, keep)
        return found

    def best_guess(self, target: TargetSpec, objects: tuple[RememberedObject, ...],
                   here: Pose, origin: Pose) -> RememberedObject | None:
        """The seen thing most likely meant when what places the target cannot be confirmed
        yet (its landmark unseen, the walls by it unseen, one window of "the farthest"):
        of the target's kind, colour and words, never one the words exclude nor one seen in
        another room than the one named; the nearest to the landmarks seen ("farthest":
        the farthest from them), else to the robot. None for a target no relation places,
        or ordered along the way ("the second door"), and where every landmark named is
        seen and no candidate fitted (but "the farthest", of which one seen is the farthest
        so far): there the words are unmet, not unconfirmed."""
        if target.ordinal or target.extreme or not (target.near or target.place):
            return None
        if target.near and target.near_how != "farthest" and \
                self._landmarks_all_seen(target, objects):
            return None  # judged against every landmark it names: unmet, not unconfirmed
        found = [o for o in self.candidates(target, objects)
                 if o.position is not None and o.credible
                 and not any(_is_excluded(o, x, target, origin) for x in target.excluded)]
        if target.attributes:
            found = [o for o in found if _has_words(o, target.attributes)] or found
        if target.place and target.place.startswith("room:"):
            room = target.place.removeprefix("room:")
            found = [o for o in found if not o.room or same_room(o.room, room)]
        if not found:
            return None
        marks = [*self.landmarks(target.near, objects),
                 *self.landmarks(target.near_also, objects)] if target.near else []

        def fit(obj: RememberedObject) -> float:
            assert obj.position is not None
            apart = [math.dist(obj.position, m) for m in _others(marks, obj.position)]
            if not apart:
                return math.dist((here.x, here.y), obj.position)
            return -min(apart) if target.near_how == "farthest" else min(apart)
        return min(found, key=fit)

    def _landmarks_all_seen(self, target: TargetSpec,
                            objects: tuple[RememberedObject, ...]) -> bool:
        """Whether every landmark the words name is remembered (both of "the two chairs")."""
        near = self.landmarks(target.near, objects)
        if target.near_also == target.near:
            return len(near) >= 2
        return bool(near) and (not target.near_also
                               or bool(self.landmarks(target.near_also, objects)))

    def _ground(self, target: TargetSpec, objects: tuple[RememberedObject, ...], here: Pose,
                origin: Pose, surfaces: Sequence[Point],
                keep: RememberedObject | None) -> RememberedObject | None:
        found = [o for o in self.candidates(target, objects) if o.position is not None
                 or not (target.ordinal or target.extreme)]
        # "the chair that is not red": an excluded one is never the goal, so never stopped at
        found = [o for o in found if not any(_is_excluded(o, x, target, origin)
                                             for x in target.excluded)]
        if target.attributes:  # "the coffee table": one labelled so first, any table else
            found = [o for o in found if _has_words(o, target.attributes)] or found
        along_the_way = bool(target.ordinal or target.extreme)
        if along_the_way and target.relation:  # "the last door on the left": beside the way
            found = [o for o in found if _beside(o, target.relation, origin)]
        elif target.relation in RELATIONS:
            low, high = RELATIONS[target.relation]
            found = [o for o in found if o.position is not None and low <= heading_difference(
                heading_of(o.position[0] - origin.x, o.position[1] - origin.y),
                origin.heading) <= high] or found
        if target.place and target.place.startswith("room:"):
            found = in_room(found, target.place.removeprefix("room:"), objects)
        elif target.place:  # "the bin in the corner"
            found = self._placed(found, target, objects, surfaces)
        if target.near:
            near = self.landmarks(target.near, objects)
            also = self.landmarks(target.near_also, objects)
            # "the table where the flowerpot is": another table will not do; keep looking
            if target.near_how in ("on", "under"):
                found = self._stacked(found, target, objects)
            else:
                found = [o for o in found if o.position is not None and landmark_fits(
                    o.position, target.near_how, _others(near, o.position),
                    _others(also, o.position), origin, self.near_radius)]
            if target.near_how in (None, "next_to"):  # right by one first, if one is
                found = _right_by(found, near, self.near_radius) or found
            if target.near_how in ("closest", "farthest"):
                return _by_landmark(found, near, target.near_how,
                                    self.near_radius * SIDED_REACH)
        if target.ordinal:
            return _in_order(found, target, origin)
        if not found:
            return None
        if target.extreme:
            return _at_end(found, target.extreme, origin)

        def gap(obj: RememberedObject) -> float:
            return math.dist((here.x, here.y), obj.position) if obj.position \
                else (obj.distance or 99.0)
        nearest = min(found, key=gap)
        kept = next((o for o in found if keep is not None and same_thing(o, keep)), None)
        if kept is not None and gap(kept) <= gap(nearest) + KEEP_SLACK:
            return kept
        return nearest

    def _placed(self, found: list[RememberedObject], target: TargetSpec,
                objects: tuple[RememberedObject, ...],
                surfaces: Sequence[Point]) -> list[RememberedObject]:
        """ "The bin in the corner": the candidates whose footprints stand so to the walls
        (rule_places). Where the perceiver tells footprints, only those (another bin will
        not do: the search goes on); where it tells none, walls and furniture look alike and
        a candidate is a point, so those that fit are preferred, any else (said); with no
        sight at all, any (said)."""
        assert target.place is not None
        what = target.describe()
        if not surfaces:
            if found:
                self.note(f"'{what}': the perceiver reports no sight, so I cannot see walls "
                          "or corners and take any that fits the rest of the words")
            return found
        placed = [o for o in found if o.position is not None]
        if not placed:
            return found
        told = any(o.footprint is not None for o in objects)
        walls = rule_places.structure(surfaces, objects) if told else np.asarray(surfaces)
        fits = []
        for obj in placed:
            rect = rule_places.Rect.of(obj)
            if rect is None:
                assert obj.position is not None
                rect = rule_places.Rect.around(obj.position)
            if rule_places.place_fits(rect, target.place, walls):
                fits.append(obj)
        if told:
            return fits
        self.note(f"'{what}': the perceiver tells no footprints, so walls and furniture look "
                  "alike to me and I prefer one that fits, else any")
        return fits or found

    def _stacked(self, found: list[RememberedObject], target: TargetSpec,
                 objects: tuple[RememberedObject, ...]) -> list[RememberedObject]:
        """ "The box under the table", "the plant on the table": by footprints and heights
        where both have them, else centres within STACKED (said: then on and under are
        alike)."""
        assert target.near_how is not None
        marks = [m for said in _said(target.near)
                 for m in objects if m.position is not None
                 and (matches_category(m.category, said)
                      or (m.label and self.kind_of_label(m.label) == said))]
        out = []
        for obj in found:
            if obj.position is None:
                continue
            for mark in marks:
                if mark is obj:
                    continue
                fits = rule_places.stacked(obj, mark, target.near_how)
                if fits is None:
                    assert mark.position is not None
                    fits = math.dist(obj.position, mark.position) <= STACKED
                    self.note(f"'{target.describe()}': no footprint or height is told, so "
                              f"'{target.near_how.replace('_', ' ')}' is judged by centres "
                              f"within {STACKED} m (on and under look alike)")
                if fits:
                    out.append(obj)
                    break
        return out


def _said(kind: str | None) -> tuple[str, ...]:
    """The kinds a word names, the broader one last: "desk" -> desk, then table."""
    if kind is None:
        return ()
    broader = SAID_FOR_BROADER.get(kind)
    return (kind, broader) if broader else (kind,)


def same_thing(obj: RememberedObject, other: RememberedObject) -> bool:
    """Whether two memories are of one object: the same kind, colour and name, about where."""
    if (obj.category, obj.colour, obj.name) != (other.category, other.colour, other.name):
        return False
    if obj.position is None or other.position is None:
        return obj.position is other.position
    return math.dist(obj.position, other.position) <= SAME_PLACE


#: Words for a room type that the buildings name otherwise (their ROOM_TYPES).
ROOM_SAID = {"lab": "laboratory", "bathroom": "washroom", "restroom": "washroom",
             "rest room": "washroom", "bath room": "washroom", "conference room": "meeting room",
             "kitchenette": "kitchen", "canteen": "kitchen", "cafeteria": "kitchen",
             "tea room": "break room", "staff room": "break room", "common room": "lounge",
             "lobby": "reception", "foyer": "reception", "entrance hall": "reception",
             "store room": "storage room", "supply room": "storage room",
             "print room": "copy room", "mail room": "copy room"}


def same_room(seen: str, said: str) -> bool:
    """Whether a room type a perceiver reported is the room the words name."""
    return bool(seen) and ROOM_SAID.get(seen, seen) == ROOM_SAID.get(said, said)


def in_room(found: list[RememberedObject], room: str,
            objects: tuple[RememberedObject, ...]) -> list[RememberedObject]:
    """ "The plant in the kitchen": where the perceiver tells rooms (some remembered object
    has one), only those in that room, so another room's plant is no goal; where it does
    not, all of them (the words cannot be checked: the robot searches wherever it leads)."""
    if not any(o.room for o in objects):
        return found
    return [o for o in found if same_room(o.room, room)]


def _others(points: list[Point], own: Point) -> list[Point]:
    """Landmark positions other than the candidate's own (a chair is not next to itself)."""
    return [p for p in points if math.dist(p, own) > 0.05]


def _right_by(found: list[RememberedObject], near: list[Point],
              radius: float) -> list[RememberedObject]:
    """The candidates within ``radius`` of a landmark (not counting themselves)."""
    return [o for o in found if o.position is not None
            and any(math.dist(o.position, p) <= radius for p in _others(near, o.position))]


def _by_landmark(found: list[RememberedObject], near: list[Point], how: str,
                 reach: float) -> RememberedObject | None:
    """ "The chair closest to the window": the candidate nearest one, once one stands within
    ``reach`` of it; "farthest from the window": the one farthest from every one, once two
    are seen to compare. Else None, and the search goes on: the first chair seen is the
    closest and the farthest of one (issue 23, language:20@10000: "Go to the table farthest
    from the window" stopped at the one table in sight, "the door nearest to the plant" at a
    door 3 m from it while the one beside it was not yet seen)."""
    def gap(obj: RememberedObject) -> float:
        assert obj.position is not None
        return min(math.dist(obj.position, p) for p in near)
    if how == "closest":
        best = min(found, key=gap, default=None)
        return best if best is not None and gap(best) <= reach else None
    return max(found, key=gap) if len(found) >= 2 else None


def landmark_fits(position: Point, how: str | None, near: Sequence[Point],
                  also: Sequence[Point], origin: Pose, radius: float) -> bool:
    """Whether a candidate at ``position`` stands so to some landmark at ``near`` (and, for
    "between", to one at ``also``); sides as seen from ``origin``."""
    if how in ("closest", "farthest"):
        return bool(near)  # which one is decided among them all (_by_landmark)
    if how == "between":
        return any(_between(position, a, b) for a in near for b in also)
    if how in ("on", "under"):  # by centres here: Matcher._stacked uses footprints
        return any(math.dist(position, n) <= STACKED for n in near)
    if how in ("in_front_of", "behind", "left_of", "right_of"):
        return any(math.dist(position, n) <= radius * SIDED_REACH
                   and _side_of(position, n, origin) == how for n in near)
    # "next to", "by": within the near radius of the remembered landmark, or a little more (a
    # big one's position is estimated at the face it was seen by: the lab's plant by the desk
    # is 1.7 m from the desk's centre, 1.8 m from where it was remembered)
    return any(math.dist(position, n) <= radius * SIDED_REACH for n in near)


def _side_of(position: Point, landmark: Point, origin: Pose) -> str:
    """Where a thing stands to a landmark, looking at the landmark from ``origin``: in front
    (nearer), behind (farther), or to its left or right (whichever is more)."""
    lx, ly = landmark[0] - origin.x, landmark[1] - origin.y
    length = math.hypot(lx, ly) or 1.0
    ux, uy = lx / length, ly / length
    dx, dy = position[0] - landmark[0], position[1] - landmark[1]
    ahead = dx * ux + dy * uy  # beyond the landmark, seen from the origin
    right = dx * uy - dy * ux  # headings clockwise from +y: (uy, -ux) is the right
    if abs(ahead) >= abs(right):
        return "behind" if ahead > 0 else "in_front_of"
    return "right_of" if right > 0 else "left_of"


def _between(position: Point, a: Point, b: Point) -> bool:
    """Near the segment from a to b, and not beyond either end."""
    ax, ay = b[0] - a[0], b[1] - a[1]
    length2 = ax * ax + ay * ay
    if length2 < 0.25:
        return False
    t = ((position[0] - a[0]) * ax + (position[1] - a[1]) * ay) / length2
    if not 0.1 <= t <= 0.9:
        return False
    closest = (a[0] + t * ax, a[1] + t * ay)
    return math.dist(position, closest) <= max(0.8, 0.3 * math.sqrt(length2))


def _is_excluded(obj: RememberedObject, excluded: TargetSpec, target: TargetSpec,
                 origin: Pose) -> bool:
    """Whether the object fits a description the instruction ruled out."""
    kind = excluded.category or target.category
    if not matches_category(obj.category, kind):
        return False
    if excluded.colour is not None and obj.colour != excluded.colour:
        return False
    if excluded.relation in RELATIONS:
        if obj.position is None:
            return False
        low, high = RELATIONS[excluded.relation]
        bearing = heading_difference(heading_of(obj.position[0] - origin.x,
                                                obj.position[1] - origin.y), origin.heading)
        return low <= bearing <= high
    return True


def _has_words(obj: RememberedObject, words: tuple[str, ...]) -> bool:
    said = f"{obj.label} {' '.join(obj.attributes)}".lower().split()
    return all(w.lower() in said for w in words)


def _beside(obj: RememberedObject, side: str, origin: Pose) -> bool:
    """On that side of the way the subgoal began along (left, right; else any side)."""
    if obj.position is None:
        return False
    _, right = _along_and_aside(obj.position, origin)
    if side.startswith("left"):
        return right <= -SIDE_OFFSET
    if side.startswith("right"):
        return right >= SIDE_OFFSET
    return True


def _along_and_aside(position: tuple[float, float], origin: Pose) -> tuple[float, float]:
    """(metres ahead along the origin's heading, metres to its right)."""
    fx, fy = heading_vector(origin.heading)
    dx, dy = position[0] - origin.x, position[1] - origin.y
    return dx * fx + dy * fy, dx * fy - dy * fx


def _in_order(found: list[RememberedObject], target: TargetSpec,
              origin: Pose) -> RememberedObject | None:
    """The ordinal-th on the side named, in the order they come along the way."""
    ranked = []
    for obj in found:
        assert obj.position is not None
        ahead, _ = _along_and_aside(obj.position, origin)
        if ahead >= -SIDE_OFFSET:  # not behind where the counting began
            ranked.append((ahead, obj))
    ranked.sort(key=lambda item: item[0])
    assert target.ordinal is not None
    return ranked[target.ordinal - 1][1] if len(ranked) >= target.ordinal else None


def _at_end(found: list[RememberedObject], extreme: str, origin: Pose) -> RememberedObject:
    def gap(obj: RememberedObject) -> float:
        return math.dist((origin.x, origin.y), obj.position) if obj.position else 0.0
    return max(found, key=gap) if extreme == "far" else min(found, key=gap)


def view_distance(target: RememberedObject, context: DecisionContext,
                  strict: bool = False) -> float | None:
    """Metres to a remembered object by a current view that shows it (the perceiver's figure:
    to its nearest point), None when no view does. ``strict``: only a sighting about where
    memory holds it (within SAME_PLACE, or a quarter of the distance) is of it; by the
    bearing alone, the next of three doors alike along a corridor counted as the one meant
    (test_rule_scenes, "take the last door on the left")."""
    here = context.pose
    for view in context.perception.views:
        for obj in view.objects:
            if (obj.category, obj.colour, obj.name) != (target.category, target.colour,
                                                        target.name) or not obj.distance:
                continue
            seen_heading = view.heading + obj.bearing
            if target.position is None:
                return obj.distance
            if strict:
                fx, fy = heading_vector(seen_heading)
                seen = (here.x + fx * obj.distance, here.y + fy * obj.distance)
                if math.dist(seen, target.position) <= max(SAME_PLACE, 0.25 * obj.distance):
                    return obj.distance
            elif abs(heading_difference(seen_heading, target.heading)) < 25:
                return obj.distance
    return None


def distance_to(target: RememberedObject, context: DecisionContext) -> float:
    """Metres to a remembered object: the current views' figure when one of them shows it
    (the freshest), else from its remembered position (or distance)."""
    seen = view_distance(target, context)
    if seen is not None:
        return seen
    if target.position is None:
        return target.distance or math.inf
    return remembered_distance(target, (context.pose.x, context.pose.y), context.map)


def remembered_distance(target: RememberedObject, point: tuple[float, float],
                        state: MapState) -> float:
    """Metres from ``point`` to a remembered object, as the success test judges: to the
    nearest point of its footprint (footprint_distance), else to where it was seen; never
    near from behind a thin thing's wall (inf)."""
    if target.behind(point):
        return math.inf
    gap = footprint_distance(target, point, state)
    assert target.position is not None
    return gap if gap is not None else math.dist(point, target.position)


def footprint_distance(target: RememberedObject, point: tuple[float, float],
                       state: MapState) -> float | None:
    """Metres from ``point`` to the nearest point of the floor ``target`` covers, as the
    success test measures; None where memory knows no footprint, or a wall the views saw
    stands in between (0.7 m from a sofa, but on the far side of the corridor's wall: 3 m
    round by the door, val-avoidance-003), or it is the far face of what
    was seen from the other side (a door on the corridor's side of the wall, from the room:
    val-multi-target-008)."""
    near = target.nearest_point(point)
    if near is None or not state.has_coordinates or not target.faces_seen_side(near) or \
            not state.sight_clear(point, near):
        return None
    return math.dist(point, near)
