"""Offline perceivers: the simulator's ground truth, and a blind one for the ablation.

The ground-truth perceivers are the one place of the agent that reads ``Observation.truth``,
and they say so (``requires`` SIM_TRUTH). Given an observation without truth (a real robot's)
they refuse, rather than report "nothing in view, free as far as I can tell".
"""

from __future__ import annotations

import math
from typing import ClassVar

from brainnav.errors import PerceptionError
from brainnav.interfaces import Capability
from brainnav.ontology import describe_category
from brainnav.perception.base import describe_view
from brainnav.types import (
    Direction,
    ObjectSighting,
    Observation,
    PerceivedObject,
    Perception,
    SimTruth,
    ViewPerception,
)

#: Objects with less of them visible than this are not reported (a sliver at the image edge).
MIN_VISIBLE_FRACTION = 0.1


def label_of(sighting: ObjectSighting) -> str:
    """The free text a perfect vision model would use: the scene's own label, else the kind's
    words with the colour ("red fire extinguisher", "grey row of chairs")."""
    if sighting.label:
        return sighting.label
    colour = sighting.colour.replace("_", " ") if sighting.colour else ""
    return " ".join(w for w in (colour, describe_category(sighting.category)) if w)


class GroundTruthPerceiver:
    """What a perfect vision model would say, read from the simulator's per-view object lists.

    It reports categories, colours, names, free-text labels and attributes (the scene file's
    own, where it gives them), distances and bearings, never the simulator's object ids, so a
    decision center built on it works unchanged on a vision model's output.
    """

    name = "ground-truth"
    requires: ClassVar[frozenset[Capability]] = frozenset({Capability.SIM_TRUTH})

    def __init__(self, step_length: float = 0.5, min_visible: float = MIN_VISIBLE_FRACTION,
                 max_range: float = 10.0) -> None:
        self.step_length = step_length
        self.min_visible = min_visible
        self.max_range = max_range

    def perceive(self, observation: Observation) -> Perception:
        truth = self._truth(observation)
        views = []
        for view, known in zip(observation.views, truth.views, strict=True):
            objects = tuple(
                PerceivedObject(category=s.category, colour=s.colour, name=s.name,
                                distance=s.distance, bearing=s.bearing, label=label_of(s),
                                attributes=s.attributes, room=s.room,
                                footprint=s.footprint)
                for s in known.objects
                if s.visible_fraction >= self.min_visible and s.distance <= self.max_range
            )
            # infinite: no surface within the simulator's ray range, so the range is honest
            free = known.free_distance if math.isfinite(known.free_distance) else self.max_range
            walkable = free >= self.step_length * 0.98
            partial = ViewPerception(direction=view.direction, heading=view.heading,
                                     objects=objects, walkable=walkable, free_distance=free)
            sight = tuple((b, min(d, self.max_range)) for b, d in known.sight)
            views.append(ViewPerception(direction=view.direction, heading=view.heading,
                                        objects=objects, walkable=walkable, free_distance=free,
                                        description=describe_view(partial), sight=sight))
        return Perception(views=tuple(views))

    def _truth(self, observation: Observation) -> SimTruth:
        truth = observation.truth
        if truth is None:
            raise PerceptionError(
                f"the {self.name} perceiver reads the simulator's truth, and this robot's "
                "observations carry none (a real robot's never do); use a perceiver that "
                "looks at the images: --perception vlm with a vision model (--base-url ...)")
        if len(truth.views) != len(observation.views):
            raise PerceptionError(
                f"the simulator's truth covers {len(truth.views)} views of "
                f"{len(observation.views)}; the {self.name} perceiver needs it for each")
        return truth


class FreeSpacePerceiver(GroundTruthPerceiver):
    """Only which ways are walkable and how far, no objects: what a simulator's navigation
    graph hands a single-expert agent such as MapGPT, which looks at the images itself."""

    name = "free-space"
    requires: ClassVar[frozenset[Capability]] = frozenset({Capability.SIM_TRUTH})

    def perceive(self, observation: Observation) -> Perception:
        full = super().perceive(observation)
        views = []
        for view in full.views:
            bare = ViewPerception(view.direction, view.heading, (), view.walkable,
                                  view.free_distance)
            views.append(ViewPerception(view.direction, view.heading, (), view.walkable,
                                        view.free_distance, describe_view(bare), view.sight))
        return Perception(tuple(views))


class BlindPerceiver:
    """The ``--without perception`` ablation: no objects, no free-space knowledge.

    Every way is reported walkable for one step, so the robot moves on guesses and learns of
    obstacles only by bumping into them.
    """

    name = "blind"
    requires: ClassVar[frozenset[Capability]] = frozenset()

    def __init__(self, step_length: float = 0.5) -> None:
        self.step_length = step_length

    def perceive(self, observation: Observation) -> Perception:
        return Perception(views=tuple(
            ViewPerception(direction=Direction(i), heading=view.heading, objects=(),
                           walkable=True, free_distance=self.step_length,
                           description=f"{Direction(i).label}: no perception")
            for i, view in enumerate(observation.views)
        ))
