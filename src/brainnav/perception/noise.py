"""Hallucination: a wrapper that makes any perceiver err the way a vision model does.

``NoisyPerceiver(inner, level, seed, targets)`` changes what ``inner`` reports. A vision
model's errors are mostly not fresh dice every frame: it misreads the same object the same way
for as long as it looks at it, and a shadow it takes for a bin is a bin from wherever that
shadow looks like one. So the model has three layers, every rate growing linearly with
``level`` (0 = none, 1 = heavy; probabilities saturate at 1):

**Persistent, per object and episode.** Each object the inner perceiver reports is tracked in
the odometry frame (same kind and colour within 0.9 m, or a quarter of the distance, is the same
object). When a track is first made it draws, once:

- *wrong colour*: its colour reported as a similar one (blue as light blue,
  :data:`~brainnav.perception.confusion.SIMILAR_COLOURS`), for the rest of the episode;
- *confused kind*: its kind reported as a look-alike (a bin as a box,
  :data:`~brainnav.perception.confusion.SIMILAR_KINDS`), for the rest of the episode.

**Phantoms of what the task asks for.** Looking along a view from a place (a 0.5 m cell) it
had not looked from, the model may see a phantom there, with probability ``phantom``: of one of
the instruction's target kinds (told by the composer, from the plan; else of a kind in view),
with the target's colour or a similar one, and its label ("blue trash can"). It stays where it
was seen (2 to 5 m away), in the odometry frame, and is seen again from any pose within
:data:`PHANTOM_VIEW_RADIUS` of where it was first seen and at least :data:`PHANTOM_MIN_SHOWN`
from it (with probability :data:`PHANTOM_RECUR` per look), and from nowhere else: come close,
or look from elsewhere, and it is gone. Memory's "seen more often than missed" filter is
what can tell it from a real object, which keeps being seen.

**Per look, correlated over nearby poses.** Each error below is drawn half from a component
keyed by the object and the robot's pose cell (0.5 m, 90 deg: the same look from the same
place gives the same error) and half afresh at each call:

- *distance error*: distances and free distances scaled by ``exp(N(0, distance_sigma))``;
- *miss*: an object left out with probability ``miss``;
- *wrong walkability*: a view's walkable flag flipped with probability ``walkable``;
- *left/right confusion*: with probability ``left_right`` per observation, the left and right
  views swap contents and every bearing changes sign.

Rates at each level (``NoiseRates.at(level)``; the same table is in docs/agent.md):

===============  =====  =====  =====  =====  =====
level             0.25   0.5    0.75   1.0   rate
===============  =====  =====  =====  =====  =====
distance_sigma   0.088  0.175  0.263  0.35   log-std
miss             0.075  0.15   0.225  0.30   per look
walkable         0.038  0.075  0.113  0.15   per view
left_right       0.038  0.075  0.113  0.15   per observation
wrong_colour     0.05   0.10   0.15   0.20   per object
confusion        0.05   0.10   0.15   0.20   per object
phantom          0.025  0.05   0.075  0.10   per view and new place
===============  =====  =====  =====  =====  =====

Everything is seeded: the same (seed, targets, observations) always give the same errors,
whatever else runs in the process (draws are hashes of their keys, not a shared generator).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, replace

from brainnav.ontology import describe_category
from brainnav.perception.base import Perceiver, describe_view
from brainnav.perception.confusion import SIMILAR_COLOURS, SIMILAR_KINDS
from brainnav.types import (
    Direction,
    Observation,
    PerceivedObject,
    Perception,
    Pose,
    ViewPerception,
    heading_difference,
    heading_of,
    heading_vector,
)

DISTANCE_SIGMA = 0.35
MISS = 0.3
WALKABLE = 0.15
LEFT_RIGHT = 0.15
WRONG_COLOUR = 0.2
CONFUSION = 0.2
PHANTOM = 0.1
#: Metres from where a phantom was first seen that it is seen from again.
PHANTOM_VIEW_RADIUS = 1.5
PHANTOM_RECUR = 0.9  # the chance it shows at each look from there
PHANTOM_HALF_ANGLE = 30.0  # degrees from a view's centre it shows in
PHANTOM_RANGE = (2.0, 5.0)  # metres from where it is first seen
#: Metres closer than which a phantom is not seen: up close, the model sees what is there.
PHANTOM_MIN_SHOWN = 1.5
#: Pose cells the correlated errors and phantoms are keyed by.
CELL = 0.5
#: Same kind and colour closer than this (or a quarter of the distance) is one object.
TRACK_RADIUS = 0.9
#: Phantoms are of a target's kind, else of one seen, else of things instructions ask for.
COMMON = ("chair", "table", "door", "trash_can", "plant", "cabinet", "window", "box", "person")

Target = tuple[str, str | None]  # (kind, colour) the instruction asks for


@dataclass(frozen=True, slots=True)
class NoiseRates:
    """The per-error probabilities and sizes at one level (see the module's table)."""

    distance_sigma: float
    miss: float
    walkable: float
    left_right: float
    wrong_colour: float
    confusion: float
    phantom: float

    @classmethod
    def at(cls, level: float) -> NoiseRates:
        def p(rate: float) -> float:
            return min(1.0, max(0.0, rate * level))

        return cls(DISTANCE_SIGMA * max(level, 0.0), p(MISS), p(WALKABLE), p(LEFT_RIGHT),
                   p(WRONG_COLOUR), p(CONFUSION), p(PHANTOM))


def _draws(*key: object) -> tuple[float, float, float, float]:
    """Four uniforms in [0, 1) that are a function of ``key`` alone (stable across runs)."""
    digest = hashlib.blake2s(repr(key).encode(), digest_size=16).digest()
    return tuple(int.from_bytes(digest[i:i + 4], "big") / 2 ** 32  # type: ignore[return-value]
                 for i in range(0, 16, 4))


def _normal(u1: float, u2: float) -> float:
    """A standard normal from two uniforms (Box-Muller)."""
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


def _pick(options: tuple[str, ...] | list[str], u: float) -> str:
    return options[min(int(u * len(options)), len(options) - 1)]


def _label(category: str, colour: str | None) -> str:
    words = describe_category(category)
    return f"{colour.replace('_', ' ')} {words}" if colour else words


@dataclass(slots=True)
class _Track:
    """One object as the noise knows it, with the errors it keeps for the episode."""

    index: int
    category: str  # as the inner perceiver reported it
    colour: str | None
    position: tuple[float, float]
    shown_category: str  # as the noise reports it
    shown_colour: str | None


@dataclass(frozen=True, slots=True)
class _Phantom:
    index: int
    category: str
    colour: str | None
    position: tuple[float, float]
    seen_from: tuple[float, float]


class NoisyPerceiver:
    """Wraps a perceiver and adds a vision model's errors (see the module doc)."""

    def __init__(self, inner: Perceiver, level: float, seed: int = 0,
                 targets: tuple[Target, ...] = ()) -> None:
        if level < 0:
            raise ValueError("the hallucination level must be 0 or more")
        self.inner = inner
        self.level = level
        self.seed = seed
        self.targets = tuple(t for t in targets if t[0])
        self.rates = NoiseRates.at(level)
        self.name = f"{inner.name}+noise{level:g}"
        self.requires = inner.requires  # the noise needs nothing the inner perceiver does not
        self._calls = 0
        self._tracks: list[_Track] = []
        self._phantoms: list[_Phantom] = []
        self._looked: set[tuple[int, int, int]] = set()  # (cell x, cell y, heading quadrant)

    @property
    def phantoms(self) -> tuple[_Phantom, ...]:
        return tuple(self._phantoms)

    def perceive(self, observation: Observation) -> Perception:
        clean = self.inner.perceive(observation)
        call = self._calls
        self._calls += 1
        if self.level <= 0:
            return clean
        pose = observation.pose
        seen = sorted({o.category for v in clean.views for o in v.objects}) or list(COMMON)
        views = [self._view(view, pose, call, seen) for view in clean.views]
        if len(views) == 4 and self._mixed(call, "left_right", pose, 0) < self.rates.left_right:
            views = _swap_left_right(views)
        return Perception(tuple(_described(v) for v in views))

    # ------------------------------------------------------------------ draws
    def _cell(self, pose: Pose, heading: float = 0.0) -> tuple[int, int, int]:
        return (round(pose.x / CELL), round(pose.y / CELL), round(heading / 90.0) % 4)

    def _mixed(self, call: int, what: str, pose: Pose, heading: float,
               *key: object) -> float:
        """A uniform that is, half the time, the pose cell's and, half the time, this call's:
        the same look from the same place tends to err the same way."""
        cell = _draws(self.seed, what, self._cell(pose, heading), *key)
        if cell[0] < 0.5:
            return cell[1]
        return _draws(self.seed, what, call, *key)[1]

    def _factor(self, call: int, pose: Pose, heading: float, *key: object) -> float:
        sigma = self.rates.distance_sigma
        if sigma <= 0:
            return 1.0
        cell = _draws(self.seed, "distance", self._cell(pose, heading), *key)
        step = _draws(self.seed, "distance", call, *key)
        # equal halves of the variance: correlated over the cell, and fresh each call
        z = (_normal(cell[0], cell[1]) + _normal(step[0], step[1])) / math.sqrt(2.0)
        return math.exp(sigma * z)

    # ------------------------------------------------------------------ views
    def _view(self, view: ViewPerception, pose: Pose, call: int,
              seen: list[str]) -> ViewPerception:
        rates = self.rates
        objects = []
        for obj in view.objects:
            track = self._track(obj, pose, view.heading)
            if self._mixed(call, "miss", pose, view.heading, track.index) < rates.miss:
                continue
            objects.append(self._shown(obj, track, call, pose, view.heading))
        self._maybe_spawn(view, pose, seen)
        objects.extend(self._phantoms_in(view, pose, call))
        free = view.free_distance * self._factor(call, pose, view.heading, "free")
        walkable = view.walkable
        if self._mixed(call, "walkable", pose, view.heading) < rates.walkable:
            walkable = not walkable
            # a hallucinated way is reported as at least one step long, a missed one as short
            free = max(free, 0.6) if walkable else min(free, 0.3)
        return replace(view, objects=tuple(objects), walkable=walkable,
                       free_distance=round(free, 3))

    def _track(self, obj: PerceivedObject, pose: Pose, heading: float) -> _Track:
        distance = obj.distance if obj.distance is not None else 2.0
        dx, dy = heading_vector(heading + obj.bearing)
        position = (pose.x + dx * distance, pose.y + dy * distance)
        radius = max(TRACK_RADIUS, 0.25 * distance)
        for track in self._tracks:
            if ((track.category, track.colour) == (obj.category, obj.colour)
                    and math.dist(track.position, position) <= radius):
                return track
        index = len(self._tracks)
        u = _draws(self.seed, "track", index, obj.category, obj.colour)
        category, colour = obj.category, obj.colour
        similar_colours = SIMILAR_COLOURS.get(colour or "", ())
        if similar_colours and u[0] < self.rates.wrong_colour:
            colour = _pick(similar_colours, u[1])
        similar_kinds = SIMILAR_KINDS.get(category, ())
        if similar_kinds and u[2] < self.rates.confusion:
            category = _pick(similar_kinds, u[3])
        track = _Track(index, obj.category, obj.colour, position, category, colour)
        self._tracks.append(track)
        return track

    def _shown(self, obj: PerceivedObject, track: _Track, call: int, pose: Pose,
               heading: float) -> PerceivedObject:
        changed = (track.shown_category, track.shown_colour) != (obj.category, obj.colour)
        distance = obj.distance
        if distance is not None:
            distance = round(distance * self._factor(call, pose, heading, track.index), 3)
        if not changed:
            return replace(obj, distance=distance)
        # the misread object is misread in words too: its label names what the model thinks
        return replace(obj, category=track.shown_category, colour=track.shown_colour,
                       label=_label(track.shown_category, track.shown_colour),
                       name=obj.name if track.shown_category == obj.category else None,
                       distance=distance)

    # ------------------------------------------------------------------ phantoms
    def _maybe_spawn(self, view: ViewPerception, pose: Pose, seen: list[str]) -> None:
        look = self._cell(pose, view.heading)
        if look in self._looked:
            return
        self._looked.add(look)
        u = _draws(self.seed, "phantom", look)
        if u[0] >= self.rates.phantom:
            return
        # not behind the wall the view faces: a phantom stands where the view is open
        farthest = min(PHANTOM_RANGE[1], view.free_distance + 0.5)
        if farthest < PHANTOM_RANGE[0] + 0.2:
            return
        more = _draws(self.seed, "phantom-where", look)
        distance = PHANTOM_RANGE[0] + u[1] * (farthest - PHANTOM_RANGE[0])
        bearing = (more[0] - 0.5) * 2 * (PHANTOM_HALF_ANGLE - 5.0)
        dx, dy = heading_vector(view.heading + bearing)
        category, colour = self._phantom_kind(u[2], u[3], more[1], more[2], seen)
        self._phantoms.append(_Phantom(len(self._phantoms), category, colour,
                                       (pose.x + dx * distance, pose.y + dy * distance),
                                       (pose.x, pose.y)))

    def _phantom_kind(self, u_target: float, u_kind: float, u_colour: float, u_which: float,
                      seen: list[str]) -> tuple[str, str | None]:
        if not self.targets:
            return _pick(seen, u_kind), None
        category, colour = self.targets[min(int(u_which * len(self.targets)),
                                            len(self.targets) - 1)]
        # mostly the very thing asked for; sometimes a look-alike of it, or a near colour
        if u_target >= 0.7 and SIMILAR_KINDS.get(category):
            category = _pick(SIMILAR_KINDS[category], u_kind)
        if colour and u_colour >= 0.7 and SIMILAR_COLOURS.get(colour):
            colour = _pick(SIMILAR_COLOURS[colour], u_kind)
        return category, colour

    def _phantoms_in(self, view: ViewPerception, pose: Pose,
                     call: int) -> list[PerceivedObject]:
        shown = []
        for phantom in self._phantoms:
            if math.dist(phantom.seen_from, (pose.x, pose.y)) > PHANTOM_VIEW_RADIUS:
                continue
            dx, dy = phantom.position[0] - pose.x, phantom.position[1] - pose.y
            distance = math.hypot(dx, dy)
            if distance < PHANTOM_MIN_SHOWN:
                continue
            bearing = heading_difference(heading_of(dx, dy), view.heading)
            if abs(bearing) > PHANTOM_HALF_ANGLE:
                continue
            if _draws(self.seed, "recur", phantom.index, call)[0] >= PHANTOM_RECUR:
                continue
            distance *= self._factor(call, pose, view.heading, "phantom", phantom.index)
            shown.append(PerceivedObject(category=phantom.category, colour=phantom.colour,
                                         distance=round(distance, 3), bearing=round(bearing, 2),
                                         label=_label(phantom.category, phantom.colour)))
        return shown


def _swap_left_right(views: list[ViewPerception]) -> list[ViewPerception]:
    """The left view's contents reported as the right's and back; bearings mirrored."""
    left, right = views[int(Direction.LEFT)], views[int(Direction.RIGHT)]

    def mirrored(source: ViewPerception, slot: ViewPerception) -> ViewPerception:
        return replace(slot, objects=tuple(replace(o, bearing=-o.bearing)
                                           for o in source.objects),
                       walkable=source.walkable, free_distance=source.free_distance)

    swapped = list(views)
    swapped[int(Direction.LEFT)] = mirrored(right, left)
    swapped[int(Direction.RIGHT)] = mirrored(left, right)
    for index in (int(Direction.FRONT), int(Direction.BACK)):
        view = swapped[index]
        swapped[index] = replace(view, objects=tuple(replace(o, bearing=-o.bearing)
                                                     for o in view.objects))
    return swapped


def _described(view: ViewPerception) -> ViewPerception:
    return replace(view, description=describe_view(view))
