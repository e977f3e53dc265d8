"""The action history H_t and recall of what was seen where.

Backtracking paths are the map's (:meth:`brainnav.mapping.MapState.shortest_path`): the
decision center names a place, the map gives the fewest-steps way there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from brainnav import ontology
from brainnav.grounding import Grounder
from brainnav.types import (
    Footprint,
    MacroAction,
    PerceivedObject,
    Perception,
    Pose,
    ViewPerception,
    heading_difference,
    heading_of,
    heading_vector,
    object_words,
)

#: Two sightings of the same kind of object closer than this are one object (the radius grows
#: with the distance they were seen at, as distance estimates do).
SAME_OBJECT_RADIUS = 0.9
#: Where memory expects to see an object again: near a view's centre, neither too close nor far,
#: with the way to it clear (the view's free distance reaches it), so that an object hidden
#: behind an obstacle is not taken for a hallucination.
EXPECT_HALF_ANGLE = 20.0
EXPECT_RANGE = (0.6, 4.0)
EXPECT_CLEARANCE = 0.6  # metres short of the object the free distance may end
#: Things that walk: their newest sighting is where they are, not an average of the old ones.
MOVING_CATEGORIES = frozenset({"person"})
#: recall_like() lists objects scoring at most this far below the best one: a clear match
#: does not come with a tail of weak ones, a close call shows every candidate.
RECALL_BAND = 0.2


#: A footprint at most this deep (metres) is a panel on a wall or in it: a door, a window, a
#: board (part of its wall's line for rule_places; reached only from the side it was seen).
FLAT = 0.15


def _local(point: tuple[float, float], centre: tuple[float, float],
           footprint: Footprint) -> tuple[float, float]:
    """``point`` along a footprint's facing (front) and across it (right), from its centre."""
    fx, fy = heading_vector(footprint.facing)
    dx, dy = point[0] - centre[0], point[1] - centre[1]
    return dx * fx + dy * fy, dx * fy - dy * fx


def footprint_nearest(point: tuple[float, float], centre: tuple[float, float],
                      footprint: Footprint) -> tuple[float, float]:
    """The point of a footprint (facing absolute) standing at ``centre`` nearest ``point``
    (``point`` itself inside it)."""
    fx, fy = heading_vector(footprint.facing)
    front, right = _local(point, centre, footprint)
    half_w, half_d = footprint.width / 2, footprint.depth / 2
    front, right = min(max(front, -half_d), half_d), min(max(right, -half_w), half_w)
    return centre[0] + front * fx + right * fy, centre[1] + front * fy - right * fx


def footprint_centre(camera: tuple[float, float], heading: float, distance: float,
                     footprint: Footprint) -> tuple[float, float]:
    """Where the centre of a footprint (facing absolute) stands that was seen from
    ``camera`` along ``heading`` (the bearing to its centre, as perceivers report it) with
    its nearest point ``distance`` metres off: the point on that bearing from which the
    rectangle's nearest point is that far (bisection; the gap grows with the range)."""
    ux, uy = heading_vector(heading)
    fx, fy = heading_vector(footprint.facing)
    along_right = abs(ux * fy - uy * fx)  # |u . right|, the right being (fy, -fx)
    along_front = abs(ux * fx + uy * fy)
    half_w, half_d = footprint.width / 2, footprint.depth / 2

    def gap(reach: float) -> float:
        return math.hypot(max(reach * along_right - half_w, 0.0),
                          max(reach * along_front - half_d, 0.0))

    low, high = distance, distance + half_w + half_d
    for _ in range(30):
        middle = (low + high) / 2
        if gap(middle) < distance:
            low = middle
        else:
            high = middle
    reach = (low + high) / 2
    return camera[0] + ux * reach, camera[1] + uy * reach


def _blend(old: tuple[float, float], old_weight: float, new: tuple[float, float],
           new_weight: float) -> tuple[float, float]:
    """The weighted mean of two estimates of one point."""
    total = old_weight + new_weight
    return ((old[0] * old_weight + new[0] * new_weight) / total,
            (old[1] * old_weight + new[1] * new_weight) / total)


def clear_along(view: ViewPerception, bearing: float) -> float:
    """Metres a view saw clear towards an absolute bearing: its sight ray nearest that bearing,
    else (a perceiver that tells no sight) its free distance straight ahead. The view's centre
    alone took a door hidden off the centre for a phantom: missed from one place, seen from
    the next, the robot went back and forth between the two for 20 steps
    (gen50000-multi-target-004)."""
    if not view.sight:
        return view.free_distance
    offset = heading_difference(bearing, view.heading)
    return min(view.sight, key=lambda ray: abs(ray[0] - offset))[1]


@dataclass(frozen=True, slots=True)
class StepMemory:
    """One entry of H_t: the actions a decision cycle took (it may hold several)."""

    step: int
    place: int
    actions: tuple[MacroAction, ...]
    collided: bool = False


@dataclass(slots=True)
class RememberedObject:
    category: str
    colour: str | None
    name: str | None
    position: tuple[float, float] | None  # odometry frame; None without the coordinate map
    place: int  # where it was last seen from
    heading: float  # absolute heading it was last seen at, from that place
    distance: float | None
    last_step: int
    times_seen: int = 1
    misses: int = 0  # looks that should have shown it and did not
    weight: float = 0.0  # evidence behind the position: sum of 1 / distance^2 of sightings
    label: str = ""  # the perceiver's own words for it, newest sighting's ("blue plastic bin")
    attributes: tuple[str, ...] = ()  # free words: colour, material, size
    room: str = ""  # the type of room the perceiver said it stands in ("kitchen"), if any
    #: the floor it covers, facing absolute (odometry frame), where the perceiver tells it
    footprint: Footprint | None = None
    #: where that footprint's centre is (odometry frame): ``position`` is where the thing
    #: was seen, at its face; this is behind the face by the depth the footprint says
    centre: tuple[float, float] | None = None

    @property
    def words(self) -> str:
        """What to match a description against: the label, else colour and category."""
        return object_words(self.label, self.colour, self.category)

    @property
    def credible(self) -> bool:
        """Seen more often than missed: a hallucinated phantom, seen once and then not where it
        should be, stops counting, while a real object keeps being seen."""
        return self.times_seen > self.misses

    def nearest_point(self, point: tuple[float, float]) -> tuple[float, float] | None:
        """The point of the floor it covers nearest ``point``, as the success test measures
        to; None where the perceiver told no footprint."""
        if self.footprint is None or self.centre is None:
            return None
        return footprint_nearest(point, self.centre, self.footprint)

    def behind(self, point: tuple[float, float]) -> bool:
        """Whether ``point`` is on the far side of a thin thing (a door, a window, a board:
        at most FLAT metres deep) from the side it was seen from: behind its wall, however
        near."""
        near = self.nearest_point(point)
        return (near is not None and self.footprint is not None
                and min(self.footprint.width, self.footprint.depth) <= FLAT
                and not self.faces_seen_side(near))

    def faces_seen_side(self, point: tuple[float, float]) -> bool:
        """Whether a point of its footprint is not on the face opposite the one it was seen
        by (``position``): a door seen from the corridor may hang on the corridor's side of
        its wall, so its far face, a wall's thickness away, says nothing of the room
        behind."""
        if self.footprint is None or self.centre is None or self.position is None:
            return True
        seen = _local(self.position, self.centre, self.footprint)
        there = _local(point, self.centre, self.footprint)
        half = (self.footprint.depth / 2, self.footprint.width / 2)
        axis = 0 if abs(seen[0]) * half[1] >= abs(seen[1]) * half[0] else 1
        opposite = -math.copysign(half[axis], seen[axis])
        return abs(there[axis] - opposite) > 0.02 or half[axis] < 0.02

    def describe(self) -> str:
        words = self.words
        if self.name:
            words += f" ({self.name})"
        where = f" at ({self.position[0]:.1f}, {self.position[1]:.1f})" if self.position else ""
        return f"{words}{where}, seen from place {self.place} at step {self.last_step}"


def _colour(obj: RememberedObject) -> str | None:
    return obj.colour or (ontology.colour_of(obj.label) if obj.label else None)


@dataclass(frozen=True, slots=True)
class Recall:
    """What memory offers the decision center at a step."""

    path: tuple[int, ...]
    objects: tuple[RememberedObject, ...]
    text: str


@dataclass
class Memory:
    """History, object memory and recall. ``enabled=False`` is the ``--without memory`` ablation:
    nothing is kept from one step to the next."""

    enabled: bool = True
    use_positions: bool = True
    history: list[StepMemory] = field(default_factory=list)
    trajectory: list[int] = field(default_factory=list)
    objects: list[RememberedObject] = field(default_factory=list)

    def observe(self, step: int, place: int, pose: Pose, perception: Perception) -> None:
        """Store what the views at a place showed, and what they failed to show."""
        if not self.enabled:
            self.objects = []
        if not self.trajectory or self.trajectory[-1] != place:
            self.trajectory.append(place)
        if not self.enabled:
            self.trajectory = self.trajectory[-1:]
        confirmed: set[int] = set()
        for view in perception.views:
            for obj in view.objects:
                confirmed.add(id(self._remember(step, place, pose, view.heading + obj.bearing,
                                                obj)))
        self._count_misses(pose, perception, confirmed)

    def _remember(self, step: int, place: int, pose: Pose, heading: float,
                  obj: PerceivedObject) -> RememberedObject:
        position = None
        if self.use_positions and obj.distance is not None:
            dx, dy = heading_vector(heading)
            position = (pose.x + dx * obj.distance, pose.y + dy * obj.distance)
        footprint = centre = None
        if obj.footprint is not None:
            footprint = replace(obj.footprint, facing=heading - obj.bearing + obj.footprint.facing)
            if position is not None and obj.distance is not None:
                centre = footprint_centre((pose.x, pose.y), heading, obj.distance, footprint)
        weight = 1.0 / max(obj.distance or 1.0, 0.5) ** 2  # near sightings measure better
        radius = max(SAME_OBJECT_RADIUS, 0.25 * (obj.distance or 0.0))
        for known in self.objects:
            if (known.category, known.colour, known.name) != (obj.category, obj.colour, obj.name):
                continue
            if (position is not None and known.position is not None
                    and math.dist(position, known.position) > radius):
                continue
            if position is not None and known.position is not None \
                    and known.category not in MOVING_CATEGORIES:
                position = _blend(known.position, known.weight, position, weight)
                if centre is not None and known.centre is not None:
                    centre = _blend(known.centre, known.weight, centre, weight)
                known.weight += weight
            else:
                known.weight = weight
            known.position, known.place, known.heading = position, place, heading
            known.distance, known.last_step = obj.distance, step
            known.times_seen += 1
            if obj.label:
                known.label = obj.label
            if obj.attributes:
                known.attributes = obj.attributes
            if obj.room:
                known.room = obj.room
            if footprint is not None:
                known.footprint = footprint
                known.centre = centre or known.centre
            return known
        remembered = RememberedObject(obj.category, obj.colour, obj.name, position, place,
                                      heading, obj.distance, step, weight=weight,
                                      label=obj.label, attributes=obj.attributes,
                                      room=obj.room, footprint=footprint, centre=centre)
        self.objects.append(remembered)
        return remembered

    def _count_misses(self, pose: Pose, perception: Perception, confirmed: set[int]) -> None:
        """An object that should be in plain view and is not counts a miss."""
        for known in self.objects:
            if id(known) in confirmed or known.position is None:
                continue
            dx, dy = known.position[0] - pose.x, known.position[1] - pose.y
            if not EXPECT_RANGE[0] <= math.hypot(dx, dy) <= EXPECT_RANGE[1]:
                continue
            distance, bearing = math.hypot(dx, dy), heading_of(dx, dy)
            if any(abs(heading_difference(bearing, view.heading)) <= EXPECT_HALF_ANGLE
                   and clear_along(view, bearing) >= distance - EXPECT_CLEARANCE
                   for view in perception.views):
                known.misses += 1

    def record(self, step: int, place: int, actions: tuple[MacroAction, ...],
               collided: bool) -> None:
        entry = StepMemory(step, place, actions, collided)
        self.history = [*self.history, entry] if self.enabled else [entry]

    def credible_objects(self) -> list[RememberedObject]:
        return [o for o in self.objects if o.credible]

    def recall(self, place: int) -> Recall:
        objects = self.credible_objects()
        here = [o for o in objects if o.place == place]
        lines = [f"Path so far: Place {' '.join(map(str, self.trajectory))}"]
        if self.history:
            lines.append("History: " + "; ".join(
                f"step {h.step}: {', '.join(a.value for a in h.actions) or 'none'}"
                + (" (blocked)" if h.collided else "") for h in self.history[-8:]))
        if here:
            lines.append(f"Seen from place {place}: " + "; ".join(o.describe() for o in here[:8]))
        others = [o for o in objects if o.place != place]
        if others:
            lines.append("Remembered elsewhere: " + "; ".join(o.describe() for o in others[:8]))
        return Recall(tuple(self.trajectory), tuple(objects), "\n".join(lines))

    def recall_like(self, description: str, grounder: Grounder,
                    limit: int = 5) -> list[tuple[RememberedObject, float]]:
        """Where was something like ``description`` seen: credible remembered objects that
        match it by meaning, best first, with their scores.

        Each object is matched by its words (the perceiver's label, else colour and category,
        and its name). A lexicon hit ("bin" for a trash can) or an exact match always counts;
        otherwise an object must reach the grounder's ``min_score`` and lie within
        :data:`RECALL_BAND` of the best. An object whose colour contradicts a colour in the
        description is left out ("the red bin" is not the blue one, however alike).
        """
        objects = self.credible_objects()
        if not objects or not description.strip():
            return []
        texts = [o.words if not o.name or o.name in o.words else f"{o.words} {o.name}"
                 for o in objects]
        wanted = ontology.colour_of(description)
        ranked = [m for m in grounder.rank(description, texts)
                  if wanted is None or _colour(objects[m.index]) in (None, wanted)]
        if not ranked:
            return []
        top = ranked[0].score
        kept = [(objects[m.index], m.score) for m in ranked
                if m.how == "exact" or (m.score >= grounder.min_score
                                        and m.score >= top - RECALL_BAND)]
        return kept[:limit]

    def revisits(self) -> int:
        """How many times the trajectory came back to a place it had left."""
        return len(self.trajectory) - len(set(self.trajectory))
