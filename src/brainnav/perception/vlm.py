"""The ``vlm`` perceiver: a vision-language model looks at the four views (the paper's VCPE).

One request carries the four labelled views (or, with ``per_view``, four requests in parallel,
one view each). The model does the paper's structured multi-stage processing per view: object
recognition into a semantic list, walkable-area labelling, relative distance estimation. Its
words are grounded with :mod:`brainnav.ontology`, so the output is the same
:class:`~brainnav.types.Perception` the ground-truth perceiver gives.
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
from brainnav.models.messages import Part
from brainnav.models.prompts import render
from brainnav.ontology import NAMES, category_of, colour_of
from brainnav.perception.base import describe_view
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
    """Stage 1 and 3 for one object."""

    name: str = Field(min_length=1, description="short name, e.g. 'blue trash can'")
    category: str = Field(description="the kind of object in one or two words, e.g. 'trash can'")
    colour: str | None = None
    position: Where = "center"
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
        partial = ViewPerception(view.direction, view.heading, objects, report.walkable, free)
        summary = describe_view(partial)
        if report.walkable_label:
            summary += f" ({report.walkable_label})"
        description = f"{summary}. {report.description}".strip()
        return ViewPerception(direction=view.direction, heading=view.heading, objects=objects,
                              walkable=report.walkable, free_distance=free,
                              description=description)


def _ground_object(seen: SeenObject) -> PerceivedObject:
    """Free words to the vocabulary: "blue plastic bin" -> trash_can, blue."""
    category = category_of(seen.category) or category_of(seen.name)
    if category is None:  # not a category the robot knows: keep the words, slugged
        category = "_".join(seen.category.lower().split()) or "object"
    colour = colour_of(seen.colour or "") or colour_of(seen.name)
    distance = seen.distance_m if seen.distance_m is None or math.isfinite(
        seen.distance_m) else None
    words = seen.name.lower()
    # a proper name the instructions use ("the main door"), as the scene names it
    name = next((named for phrase, (_, named) in NAMES.items() if phrase in words), None)
    return PerceivedObject(category=category, colour=colour, name=name, distance=distance,
                           bearing=BEARINGS[seen.position], label=seen.name)


__all__ = ["PerceptionReply", "SeenObject", "ViewReport", "VlmPerceiver"]
