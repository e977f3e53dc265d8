"""MapGPT (Chen et al., 2024), the paper's baseline: one model as a single expert.

One model call per step sees everything: the instruction, the history of actions, the
trajectory, the map text ("Place 4 is connected with Places 6, 8"), supplementary unvisited
places, its previous plan, and the image of every place observed so far ("Image k" shows Place
k; a place seen again gets its newest image). The prompt therefore grows with the episode, and
past 20 images the episode is stopped without a call, as MapGPT does with GPT-4o. Options are
lettered: the navigable neighbours of the current place, and stop from step 3 on. The reply has
``Thought``, ``New Planning`` and ``Action`` (a letter). There are no coordinates, no absolute
headings, no separate perception and no experience reuse.

One difference on purpose: MapGPT takes option 0 when a reply fails to parse; here the reply is
sent back with the reason, and after the client's repairs the step fails with a typed error, so
a parsing failure is never mistaken for the model's choice.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field, field_validator

from brainnav.decision.base import DecisionContext
from brainnav.errors import ModelError, UsageError
from brainnav.interfaces import Capability
from brainnav.mapping import Candidate, MapState
from brainnav.models import ModelClient, ReplyRejected
from brainnav.models.images import encode_image, image_part, text_part
from brainnav.models.messages import Part
from brainnav.models.prompts import render
from brainnav.types import Action, ActionKind, Decision, MacroAction, Subgoal

#: MapGPT's limit: GPT-4o took at most 20 images per request.
MAX_IMAGES = 20
#: MapGPT offers stop from this step on.
STOP_AFTER = 3
_WORDS = ("go forward", "turn right", "turn around", "turn left")
_LETTER = re.compile(r"\b([A-Z])\b")


class MapGptReply(BaseModel):
    model_config = ConfigDict(populate_by_name=True)

    thought: str = Field(alias="Thought")
    new_planning: str = Field(alias="New Planning")
    action: str = Field(alias="Action")

    @field_validator("new_planning", mode="before")
    @classmethod
    def _joined(cls, value: Any) -> Any:
        return "\n".join(map(str, value)) if isinstance(value, list) else value

    @field_validator("action")
    @classmethod
    def _letter(cls, value: str) -> str:
        found = _LETTER.search(value.strip().upper().rstrip("."))
        if found is None:
            raise ValueError("Action must be a single capital letter such as A")
        return found.group(1)


@dataclass(frozen=True, slots=True)
class _Option:
    letter: str
    text: str
    candidate: Candidate | None  # None: stop


class MapGptDecisionCenter:
    name = "mapgpt"
    # the images go to its model
    requires: ClassVar[frozenset[Capability]] = frozenset({Capability.RGB})

    def __init__(self, client: ModelClient, max_images: int = MAX_IMAGES,
                 stop_after: int = STOP_AFTER) -> None:
        self.client = client
        self.max_images = max_images
        self.stop_after = stop_after
        self.calls = 0
        self._images: dict[int, str] = {}  # place -> data URL, in the order first observed
        self._history: list[str] = []
        self._planning = "Navigation has just started, with no planning yet."
        self._start: int | None = None

    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        """MapGPT plans in its replies: the one subgoal is the instruction in words."""
        if not instruction.strip():
            raise UsageError("the instruction is empty; say where to go, e.g. "
                             "'Find a blue trash can'")
        self._images, self._history, self._start = {}, [], None
        self._planning = "Navigation has just started, with no planning yet."
        return (Subgoal.in_words(instruction),)

    def decide(self, context: DecisionContext) -> Decision:
        state = context.map
        if self._start is None:
            self._start = state.current
        self._observe(context)
        options = self._options(context)
        if len(self._images) > self.max_images:
            return Decision(thought=f"Exceeded the image limit ({len(self._images)} images > "
                            f"{self.max_images}); stopping, as MapGPT does.",
                            plan=(self._planning,), action=Action(ActionKind.STOP),
                            commands=(MacroAction.STOP,))
        letters = {o.letter: o for o in options}
        self.calls += 1
        reply = self.client.complete(self._messages(context, options), MapGptReply,
                                     purpose="mapgpt",
                                     check=lambda r: _check_letter(r, letters))
        chosen = letters[reply.action]
        self._planning = reply.new_planning.strip() or self._planning
        self._history.append(f"step {context.step}: {chosen.text.split(' which ')[0]}")
        return self._decision(reply, chosen)

    # ------------------------------------------------------------------- inputs
    def _observe(self, context: DecisionContext) -> None:
        """Keep the newest image of every navigable place in view."""
        if context.observation is None:
            raise ModelError("MapGPT needs the camera images; the robot gave none")
        settings = self.client.settings
        for candidate in self._navigable(context.map):
            view = context.observation.view(candidate.direction)
            self._images[candidate.place] = encode_image(
                view.rgb, settings.image_width, settings.image_height, settings.image_quality)

    def _navigable(self, state: MapState) -> list[Candidate]:
        return [c for c in state.candidates if state.navigable(c)]

    def _options(self, context: DecisionContext) -> list[_Option]:
        moves = self._navigable(context.map)
        texts: list[tuple[str, Candidate | None]] = [
            (f"{_WORDS[int(c.direction)]} to Place {c.place} which is corresponding to Image "
             f"{c.place}", c) for c in moves]
        # stop from step 3 on, first as in MapGPT; also when nothing else can be done
        if context.step >= self.stop_after or not moves:
            texts.insert(0, ("stop", None))
        return [_Option(chr(65 + i), text, c) for i, (text, c) in enumerate(texts)]

    def _messages(self, context: DecisionContext,
                  options: list[_Option]) -> list[dict[str, Any]]:
        state = context.map
        trajectory = "Place " + " ".join(map(str, context.recall.path))
        in_view = {c.place for c in state.candidates}
        supplementary = "\n".join(
            f"Place {p}, which is corresponding to Image {p}" for p in self._images
            if p not in context.recall.path and p not in in_view) or "Nothing yet."
        text = render("mapgpt_user", instruction=context.instruction,
                      history=", ".join(self._history)
                      or "The navigation has just begun, with no history.",
                      trajectory=trajectory, map=state.connectivity_text() or "nothing yet",
                      supplementary=supplementary, previous_plan=self._planning,
                      step=context.step,
                      options=str([f"{o.letter}. {o.text}" for o in options]))
        parts: list[Part] = [text_part(text)]
        detail = self.client.settings.image_detail
        for place, url in self._images.items():
            parts.extend((text_part(f"Image {place}:"), image_part(url, detail, f"place {place}")))
        return [{"role": "system", "content": render("mapgpt_system", start=self._start)},
                {"role": "user", "content": parts}]

    def _decision(self, reply: MapGptReply, chosen: _Option) -> Decision:
        plan = tuple(line.strip() for line in reply.new_planning.splitlines() if line.strip())
        if chosen.candidate is None:
            return Decision(thought=reply.thought.strip(), plan=plan,
                            action=Action(ActionKind.STOP), commands=(MacroAction.STOP,))
        candidate = chosen.candidate
        return Decision(thought=reply.thought.strip(), plan=plan,
                        action=Action(ActionKind.MOVE, candidate.place),
                        commands=candidate.commands)

    @property
    def image_count(self) -> int:
        return len(self._images)


def _check_letter(reply: MapGptReply, letters: dict[str, _Option]) -> None:
    if reply.action not in letters:
        raise ReplyRejected(f"Action {reply.action} is not an option; choose one of "
                            f"{', '.join(letters)}")
