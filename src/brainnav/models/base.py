"""The :class:`Model` protocol and the values that cross it.

A model answers one :class:`Request` with one :class:`Reply`. Everything else the client does
(retry, response-format fallback, repair, record/replay, cache, usage metering) is a wrapper: a
Model that holds another Model as ``inner`` and adds one behaviour around it. The
OpenAI-compatible client (:mod:`brainnav.models.openai_chat`), a replayed recording and the
test double (:mod:`brainnav.models.fake`) sit at the bottom of such a stack.

One logical call can take several replies (repairs) and several HTTP requests (retries,
fallbacks). What it cost is accumulated in the request's :class:`Trace`, which every layer of
one call shares, so a call that fails half-way still tells how many requests it took.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal, Protocol, TypeVar, runtime_checkable

from pydantic import BaseModel

from brainnav.errors import ModelError, ModelUnavailableError
from brainnav.models.messages import Message

Mode = Literal["json_schema", "json_object", "text"]
Source = Literal["server", "replay", "cache"]
#: Raises ``ReplyRejected`` (a ValueError) with a reason the model can act on.
Check = Callable[[Any], None]
M = TypeVar("M", bound="Model")


@dataclass
class Trace:
    """What one logical call did so far. Leaves (the HTTP client, a replay, a cache hit, a fake)
    add each request and reply; the repair layer adds the replies it refused."""

    requests: int = 0  # HTTP requests sent (a replay repeats the recorded figure)
    replies: int = 0  # replies read (1 + repairs asked)
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0  # the server's answering time, summed over answered requests
    source: Source = "server"  # the last source other than the server, if any
    response_format: str = ""  # the mode of the last answered request
    rejected: list[str] = field(default_factory=list)
    raw_reply: str = ""  # the last reply text received
    sent: tuple[Message, ...] = ()  # the messages of the last answered request

    def answered(self, request: Request, reply: Reply) -> None:
        self.requests += reply.requests
        self.prompt_tokens += reply.prompt_tokens
        self.completion_tokens += reply.completion_tokens
        self.latency_s += reply.latency_s
        if reply.source != "server":
            self.source = reply.source
        self.response_format = request.response_format if request.schema else "text"
        self.raw_reply = reply.text
        self.sent = request.messages

    def unanswered(self) -> None:
        """A request that got no usable answer (an error status, a timeout)."""
        self.requests += 1


@dataclass(frozen=True, slots=True)
class Request:
    """One question: messages, and optionally the schema the reply must follow."""

    messages: tuple[Message, ...]
    purpose: str = "call"  # perception, perception:front, decision, mapgpt, check
    schema: type[BaseModel] | None = None  # None: free text, no response format
    check: Check | None = None  # run on the validated reply (repair layer)
    response_format: Mode = "json_schema"  # how the schema travels (response-format layer)
    trace: Trace = field(default_factory=Trace, compare=False, repr=False)

    def followed_by(self, *messages: Message) -> Request:
        """The same request with messages appended (one trace: it is the same call)."""
        return replace(self, messages=(*self.messages, *messages))


@dataclass(frozen=True, slots=True)
class Reply:
    """One reply. ``response`` is the OpenAI-shaped JSON it came from (recordings keep it)."""

    text: str
    response: Mapping[str, Any] = field(default_factory=dict)
    model: str = ""  # the model that was asked
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    requests: int = 1
    source: Source = "server"
    value: BaseModel | None = None  # set once the repair layer validated the text


@runtime_checkable
class Model(Protocol):
    """Anything that answers a request: an endpoint, a recording, a fake, or a wrapper."""

    def complete(self, request: Request) -> Reply: ...


class Wrapper:
    """Base of the layers: a Model around ``inner`` that adds one behaviour."""

    def __init__(self, inner: Model) -> None:
        self.inner = inner

    def complete(self, request: Request) -> Reply:  # pragma: no cover - every layer overrides
        return self.inner.complete(request)


def find_layer(model: Model, kind: type[M]) -> M | None:
    """The outermost layer of type ``kind`` in a stack (None when there is none)."""
    current: object = model
    while current is not None:
        if isinstance(current, kind):
            return current
        current = getattr(current, "inner", None)
    return None


class TransientError(ModelUnavailableError):
    """A request that may work if sent again: 408, 409, 429, 5xx, a timeout, a lost connection.

    ``retry_after`` is the server's ``Retry-After`` in seconds, when it sent one."""

    def __init__(self, where: str, reason: str, retry_after: float | None = None) -> None:
        self.where = where
        self.reason = reason
        self.retry_after = retry_after
        super().__init__(f"{where}: {reason}")


class FormatRefused(ModelError):
    """The server answered 400/422 to a request with a response format."""


__all__ = ["Check", "FormatRefused", "Mode", "Model", "Reply", "Request", "Source", "Trace",
           "TransientError", "Wrapper", "find_layer"]
