"""The ``vlm`` perceiver: a vision-language model looks at the four views (the paper's VCPE).

One request carries the four labelled views (or, with ``per_view``, four requests in parallel,
one view each). The model does the paper's structured multi-stage processing per view: object
recognition into a semantic list, walkable-area labelling, relative distance estimation.

Objects are reported in free text: a label in the model's words ("red fire extinguisher"),
the kind in a word or two, colour, material, size and other attributes, distance and bearing.
The label stays what the model said (``PerceivedObject.label``); it is mapped to an ontology
kind only when its head noun is one (:func:`brainnav.models.labels.kind_of`), otherwise the
category is the label's head words slugged ("lava_lamp"), never a kind it was forced into.
The output is the same :class:`~brainnav.types.Perception` the ground-truth perceiver gives.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from typing import Any, ClassVar, Literal

from pydantic import BaseModel, Field, model_validator

from brainnav.errors import PerceptionError
from brainnav.interfaces import Capability
from brainnav.models import ModelClient, ReplyRejected
from brainnav.models.images import encode_image, image_part, text_part
from brainnav.models.labels import kind_of, slug
from brainnav.models.messages import Part
from brainnav.models.prompts import render
from brainnav.ontology import NAMES, colour_of
from brainnav.perception.base import describe_object
from brainnav.types import (
    DirectionLabel,
    Observation,
    PerceivedObject,
    Perception,
    View,
    ViewPerception,
)

ViewName = DirectionLabel
Where = Literal["left", "slightly left", "center", "slightly right", "right"]
#: Bearing (degrees from the view's centre, clockwise) of each position word.
BEARINGS: dict[str, float] = {"left": -30.0, "slightly left": -12.0, "center": 0.0,
                              "slightly right": 12.0, "right": 30.0}
MAX_RANGE = 10.0


class SeenObject(BaseModel):
    """Stage 1 and 3 for one object, in free words."""

    name: str = Field(min_length=1, max_length=160, description=(
        "what it is, in your own words, with its colour, e.g. 'red fire extinguisher', "
        "'blue plastic trash can'"))
    category: str = Field(default="", max_length=80, description=(
        "the kind of object in one or two words, e.g. 'fire extinguisher', 'trash can'"))
    colour: str | None = None
    material: str | None = Field(default=None, max_length=40,
                                 description="e.g. 'metal', 'wood', 'plastic'")
    size: str | None = Field(default=None, max_length=40,
                             description="e.g. 'small', 'large', 'knee-high'")
    attributes: list[str] = Field(default_factory=list, max_length=8, description=(
        "other visible qualities: shape, state, text written on it"))
    position: Where = "center"
    bearing_deg: float | None = Field(default=None, ge=-60, le=60, description=(
        "degrees from the image's centre, right positive, when you can tell more finely"))
    distance_m: float | None = Field(default=None, ge=0, le=50)


class ViewReport(BaseModel):
    """The three stages for one image."""

    view: ViewName
    description: str
    objects: list[SeenObject] = Field(default_factory=list)  # stage 1: the semantic list
    walkable: bool  # stage 2: can the robot drive one step this way
    walkable_label: str = ""  # "clear corridor", "blocked by a table"
    free_distance_m: float = Field(ge=0, le=50)  # stage 3: how far before an obstacle


class PerceptionReply(BaseModel):
    views: list[ViewReport]

    @model_validator(mode="after")
    def _each_view_once(self) -> PerceptionReply:
        names = [v.view for v in self.views]
        if len(set(names)) != len(names):
            raise ValueError(f"each view must appear once; got {names}")
        return self


class VlmPerceiver:
    """Perception by a vision-language model through an OpenAI-compatible endpoint."""

    name = "vlm"
    requires: ClassVar[frozenset[Capability]] = frozenset({Capability.RGB})

    def __init__(self, client: ModelClient, step_length: float = 0.5) -> None:
        self.client = client
        self.step_length = step_length

    def perceive(self, observation: Observation) -> Perception:
        views = observation.views
        if not views or not all(v.rgb.size for v in views):
            raise PerceptionError(f"the {self.name} perceiver looks at the views' images, and "
                                  "this observation has none (a robot without a camera?)")
        if self.client.settings.per_view:
            with ThreadPoolExecutor(max_workers=len(views)) as pool:
                reports = list(pool.map(self._ask_one, views))
        else:
            reports = self._ask_all(views)
        return Perception(tuple(self._ground(view, report)
                                for view, report in zip(views, reports, strict=True)))

    def perceive_view(self, view: View) -> ViewPerception:
        """One view on its own (one request), as ``per_view`` perceives each: pipelined
        sensing calls it as soon as the robot has taken the view, while it turns on."""
        if not view.rgb.size:
            raise PerceptionError(f"the {self.name} perceiver looks at the views' images, and "
                                  f"the {view.direction.label} view has none")
        return self._ground(view, self._ask_one(view))

    # ---------------------------------------------------------------- requests
    def _messages(self, views: tuple[View, ...] | list[View]) -> list[dict[str, Any]]:
        settings = self.client.settings
        labels = ", ".join(v.direction.label for v in views)
        intro = (render("perception_view", view=labels) if len(views) == 1 else
                 render("perception_user", count=len(views), views=labels))
        parts: list[Part] = [text_part(intro)]
        for view in views:
            parts.append(text_part(f"Image {view.direction.label}:"))
            parts.append(image_part(encode_image(view.rgb, settings.image_width,
                                                 settings.image_height, settings.image_quality),
                                    settings.image_detail, view.direction.label))
        return [{"role": "system", "content": render("perception_system",
                                                     step_length=self.step_length)},
                {"role": "user", "content": parts}]

    def _ask_all(self, views: tuple[View, ...]) -> list[ViewReport]:
        wanted = {v.direction.label for v in views}

        def complete(reply: PerceptionReply) -> None:
            missing = wanted - {v.view for v in reply.views}
            if missing:
                raise ReplyRejected(f"views {sorted(missing)} are missing: give one entry for "
                                    "each image")

        reply = self.client.complete(self._messages(views), PerceptionReply,
                                     purpose="perception", check=complete)
        by_view = {v.view: v for v in reply.views}
        return [by_view[v.direction.label] for v in views]

    def _ask_one(self, view: View) -> ViewReport:
        def same_view(reply: ViewReport) -> None:
            if reply.view != view.direction.label:
                raise ReplyRejected(f"this image is the {view.direction.label} view, not "
                                    f"{reply.view}")

        return self.client.complete(self._messages([view]), ViewReport,
                                    purpose=f"perception:{view.direction.label}",
                                    check=same_view)

    # ---------------------------------------------------------------- grounding
    def _ground(self, view: View, report: ViewReport) -> ViewPerception:
        objects = tuple(_ground_object(o) for o in report.objects)
        free = min(report.free_distance_m, MAX_RANGE)
        way = f"walkable for {free:.1f} m" if report.walkable else f"blocked at {free:.1f} m"
        seen = "; ".join(_with_attributes(o) for o in objects[:8]) or "nothing notable"
        summary = f"{view.direction.label}: {way}; sees {seen}"
        if report.walkable_label:
            summary += f" ({report.walkable_label})"
        description = f"{summary}. {report.description}".strip()
        return ViewPerception(direction=view.direction, heading=view.heading, objects=objects,
                              walkable=report.walkable, free_distance=free,
                              description=description)


def _ground_object(seen: SeenObject) -> PerceivedObject:
    """The model's words kept, and grounded where they fit: "blue plastic bin" is a
    trash_can; "lava lamp" stays lava_lamp (a kind it does not know is no kind it is)."""
    label = " ".join(seen.name.split())
    kind_words = " ".join(seen.category.split())
    category = (kind_of(kind_words) if kind_words else None) or kind_of(label) or slug(
        kind_words or label)
    colour = colour_of(seen.colour or "") or colour_of(label)
    distance = seen.distance_m if seen.distance_m is None or math.isfinite(
        seen.distance_m) else None
    bearing = seen.bearing_deg if seen.bearing_deg is not None and math.isfinite(
        seen.bearing_deg) else BEARINGS[seen.position]
    words = label.lower()
    # a proper name the instructions use ("the main door"), as the scene names it
    name = next((named for phrase, (_, named) in NAMES.items() if phrase in words), None)
    attributes = tuple(dict.fromkeys(
        a for a in (_word(seen.colour), _word(seen.material), _word(seen.size),
                    *(_word(a) for a in seen.attributes)) if a))
    return PerceivedObject(category=category, colour=colour, name=name, distance=distance,
                           bearing=bearing, label=label, attributes=attributes)


def _word(text: str | None) -> str:
    return " ".join((text or "").lower().split())


def _with_attributes(obj: PerceivedObject) -> str:
    """The object as the decision prompt reads it, attributes the label does not say added."""
    text = describe_object(obj)
    extra = [a for a in obj.attributes if a not in obj.label.lower()]
    if not extra:
        return text
    words = obj.label or obj.category.replace("_", " ")
    return text.replace(words, f"{words} ({', '.join(extra)})", 1)


__all__ = ["PerceptionReply", "SeenObject", "ViewReport", "VlmPerceiver"]
