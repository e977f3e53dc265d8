"""Usage metering: one :class:`CallRecord` per logical call, collected by a :class:`UsageMeter`.

:class:`Metered` is the outermost layer of a stack. It gives each call a fresh trace, lets the
layers below fill it, and turns it into a record whether the call succeeded or not: what was
sent (the rendered prompt, each image's label, size and bytes), what came back (the raw reply,
the parsed reply), retries, tokens, latency and cost from the price table. One meter may be
shared by every client of a run; ``meter.drain()`` gives the calls since the last drain, which
the agent stores with each step.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, replace
from typing import Any

from brainnav.errors import ModelError
from brainnav.models.base import Model, Reply, Request, Source, Trace, Wrapper
from brainnav.models.config import Price, redact
from brainnav.models.messages import Message, all_images, render_prompt
from brainnav.models.repair import truncate

#: The ``system_fingerprint`` of brainnav.models.scripted's answers (priced at zero).
SCRIPTED = "brainnav-scripted"
#: Characters of a raw reply kept in a record (a runaway reply must not bloat the log).
RAW_REPLY_LIMIT = 20_000


@dataclass(frozen=True, slots=True)
class ImageInfo:
    label: str
    width: int
    height: int
    bytes: int

    def to_dict(self) -> dict[str, Any]:
        return {"label": self.label, "width": self.width, "height": self.height,
                "bytes": self.bytes}


@dataclass(frozen=True, slots=True)
class CallRecord:
    """One logical model call, as the episode record keeps it."""

    purpose: str  # perception, perception:front, decision, mapgpt, check
    model: str
    source: Source = "server"  # server | replay | cache
    requests: int = 0  # HTTP requests sent (retries and format fallbacks included)
    replies: int = 0  # replies read (1 + repairs asked)
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    cost_usd: float | None = None  # None: no price for this model
    response_format: str = ""
    error: str | None = None
    rejected: tuple[str, ...] = ()  # why each repaired reply was refused
    prompt: str = ""  # every text part sent, "[role]" before each message
    images: tuple[ImageInfo, ...] = ()
    raw_reply: str = ""
    parsed_reply: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"purpose": self.purpose, "model": self.model, "source": self.source,
                "requests": self.requests, "replies": self.replies,
                "prompt_tokens": self.prompt_tokens,
                "completion_tokens": self.completion_tokens, "latency_s": self.latency_s,
                "cost_usd": self.cost_usd, "response_format": self.response_format,
                "error": self.error, "rejected": list(self.rejected), "prompt": self.prompt,
                "images": [i.to_dict() for i in self.images], "raw_reply": self.raw_reply,
                "parsed_reply": self.parsed_reply}


class UsageMeter:
    """Collects the records of every client that shares it (thread-safe)."""

    def __init__(self) -> None:
        self._records: list[CallRecord] = []
        self._drained = 0
        self._lock = threading.Lock()

    @property
    def records(self) -> list[CallRecord]:
        """Every record so far, drained or not."""
        with self._lock:
            return list(self._records)

    def add(self, record: CallRecord) -> None:
        with self._lock:
            self._records.append(record)

    def drain(self) -> list[CallRecord]:
        """The records added since the last drain, oldest first."""
        with self._lock:
            fresh = self._records[self._drained:]
            self._drained = len(self._records)
        return fresh

    def drain_dicts(self) -> list[dict[str, Any]]:
        """:meth:`drain` as the dicts an episode record stores (what ``Agent`` is given)."""
        return [record.to_dict() for record in self.drain()]

    def totals(self) -> dict[str, float]:
        """Sums over every record (drained or not)."""
        records = self.records
        return {"calls": len(records),
                "prompt_tokens": sum(r.prompt_tokens for r in records),
                "completion_tokens": sum(r.completion_tokens for r in records),
                "latency_s": round(sum(r.latency_s for r in records), 6),
                "cost_usd": round(sum(r.cost_usd or 0.0 for r in records), 8)}


class Metered(Wrapper):
    """Adds a :class:`CallRecord` to ``meter`` for every call, failed ones included."""

    def __init__(self, inner: Model, meter: UsageMeter, model: str,
                 price: Price | None = None) -> None:
        super().__init__(inner)
        self.meter = meter
        self.model = model  # the name records carry (and that prices are looked up by)
        self.price = price

    def complete(self, request: Request) -> Reply:
        request = replace(request, trace=Trace())  # this call's own tally
        reply: Reply | None = None
        error: str | None = None
        try:
            reply = self.inner.complete(request)
            return reply
        except Exception as failure:
            # a known failure says what happened in its message; anything else is a bug
            error = redact(str(failure) if isinstance(failure, ModelError)
                           else f"{type(failure).__name__}: {failure}")
            raise
        finally:
            self.meter.add(self.record(request, reply, error))

    def record(self, request: Request, reply: Reply | None, error: str | None) -> CallRecord:
        trace = request.trace
        sent = trace.sent or request.messages  # a call that failed before any answer
        value = reply.value if reply is not None else None
        # a scripted server costs nothing, whatever model name the settings asked it for
        scripted = reply is not None and reply.response.get("system_fingerprint") == SCRIPTED
        return CallRecord(
            purpose=request.purpose, model=self.model, source=trace.source,
            requests=trace.requests, replies=trace.replies, prompt_tokens=trace.prompt_tokens,
            completion_tokens=trace.completion_tokens, latency_s=round(trace.latency_s, 6),
            cost_usd=0.0 if scripted else self.cost(trace),
            response_format=trace.response_format, error=error,
            rejected=tuple(trace.rejected), prompt=render_prompt(sent), images=images_of(sent),
            raw_reply=truncate(trace.raw_reply, RAW_REPLY_LIMIT),
            parsed_reply=(value.model_dump(mode="json", by_alias=True)
                          if value is not None else None))

    def cost(self, trace: Trace) -> float | None:
        if self.price is None:
            return None
        if trace.source == "cache":
            return 0.0  # already paid for
        return round((trace.prompt_tokens * self.price.input
                      + trace.completion_tokens * self.price.output) / 1e6, 8)


def images_of(messages: tuple[Message, ...]) -> tuple[ImageInfo, ...]:
    infos = []
    for number, image in enumerate(all_images(messages), 1):
        width, height = image.size()
        infos.append(ImageInfo(image.label or f"image-{number}", width, height,
                               len(image.data())))
    return tuple(infos)


__all__ = ["RAW_REPLY_LIMIT", "CallRecord", "ImageInfo", "Metered", "UsageMeter", "images_of"]
