"""ResponseFormat: how a request's schema travels, and falling back when a server refuses it.

``json_schema`` sends the schema as the response format; ``json_object`` asks for JSON mode and
writes the schema into the system prompt; ``text`` only writes it into the prompt (the reply's
JSON is then found in the text). With ``fallback`` on (``structured = "auto"``) a server that
answers 400/422 to a format is asked again with the next one, and the format that worked is
kept for the rest of the run (every later call starts there).
"""

from __future__ import annotations

import logging
import threading
from dataclasses import replace
from typing import cast

from pydantic import BaseModel

from brainnav.models.base import FormatRefused, Mode, Model, Reply, Request, Wrapper
from brainnav.models.messages import Message
from brainnav.models.structured import MODES, schema_note

log = logging.getLogger(__name__)


class ResponseFormat(Wrapper):
    def __init__(self, inner: Model, mode: Mode = "json_schema", fallback: bool = True) -> None:
        super().__init__(inner)
        if mode not in MODES:
            raise ValueError(f"response format must be one of {', '.join(MODES)}; got {mode!r}")
        self._mode: Mode = mode
        self.fallback = fallback
        self._lock = threading.Lock()  # per-view perception asks from several threads

    @property
    def mode(self) -> Mode:
        return self._mode

    def complete(self, request: Request) -> Reply:
        if request.schema is None:  # free text: nothing to shape
            return self.inner.complete(request)
        while True:
            mode = self._mode
            try:
                return self.inner.complete(shaped(request, request.schema, mode))
            except FormatRefused:
                if not self._downgrade(mode):
                    raise

    def _downgrade(self, mode: Mode) -> bool:
        if not self.fallback or mode == MODES[-1]:
            return False
        with self._lock:
            if self._mode == mode:  # another thread may have stepped down already
                self._mode = cast(Mode, MODES[MODES.index(mode) + 1])
                log.warning("the server refused response format %s; using %s", mode, self._mode)
        return True


def shaped(request: Request, schema: type[BaseModel], mode: Mode) -> Request:
    """The request in ``mode``: below JSON schema, the schema goes into the system prompt."""
    messages = request.messages if mode == "json_schema" else with_schema_note(
        request.messages, schema)
    return replace(request, messages=messages, response_format=mode)


def with_schema_note(messages: tuple[Message, ...],
                     schema: type[BaseModel]) -> tuple[Message, ...]:
    """The schema in the first system prompt (some chat templates allow only one)."""
    note = schema_note(schema)
    for index, message in enumerate(messages):
        if message.role == "system" and isinstance(message.content, str):
            noted = Message.system(f"{message.content}\n\n{note}")
            return (*messages[:index], noted, *messages[index + 1:])
    return (Message.system(note), *messages)


__all__ = ["ResponseFormat", "shaped", "with_schema_note"]
