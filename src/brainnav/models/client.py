"""An OpenAI-compatible chat client with retries, structured output, repair and accounting.

One :meth:`ModelClient.complete` call is one logical question: it may take several HTTP
requests (retries on 429, 5xx, timeouts and lost connections, with exponential backoff; a
fallback to a simpler response format when the server refuses one) and several replies (a
reply that breaks the schema, or names an invalid option, is sent back with the reason and
asked again, up to ``settings.repairs`` times). Each logical call leaves a :class:`CallRecord`
with tokens, latency and cost, which the agent writes into the episode log.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, TypeVar

from pydantic import BaseModel

from brainnav.errors import (
    MissingDependencyError,
    ModelConfigError,
    ModelError,
    ModelReplyError,
    ModelUnavailableError,
)
from brainnav.models.config import ModelSettings, redact
from brainnav.models.recording import Cache, Recorder, Replayer, request_key
from brainnav.models.structured import (
    MODES,
    ReplyRejected,
    parse_reply,
    response_format,
    schema_note,
)
from brainnav.models.tokens import message_tokens, text_tokens

log = logging.getLogger(__name__)
T = TypeVar("T", bound=BaseModel)
Messages = list[dict[str, Any]]


@dataclass
class CallRecord:
    """One logical model call, as the episode log keeps it."""

    purpose: str  # perception, perception:front, decision, mapgpt, check
    model: str
    source: str = "server"  # server | replay | cache
    requests: int = 0  # HTTP requests sent (retries and format fallbacks included)
    replies: int = 0  # replies read (1 + repairs asked)
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    cost_usd: float | None = None
    images: int = 0
    response_format: str = ""
    error: str | None = None
    rejected: list[str] = field(default_factory=list)  # why each repaired reply was refused

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class _Reply:
    content: str
    prompt_tokens: int
    completion_tokens: int
    latency: float
    source: str
    requests: int  # HTTP requests it took (a replay repeats the recorded figure)


class ModelClient:
    """Talks to one OpenAI-compatible endpoint. Thread-safe (per-view perception is parallel)."""

    def __init__(self, settings: ModelSettings) -> None:
        self.settings = settings
        self.calls: list[CallRecord] = []
        self._drained = 0
        self._lock = threading.Lock()
        self._mode = "json_schema" if settings.structured == "auto" else settings.structured
        self._recorder = Recorder(settings.record_dir) if settings.record_dir else None
        self._replayer = Replayer(settings.replay_dir) if settings.replay_dir else None
        self._cache = Cache(settings.cache_dir) if settings.cache_dir else None
        if self._replayer is not None and self._replayer.meta.get("structured"):
            self._mode = self._replayer.meta["structured"]
        self._openai: Any = None if self._replayer else self._make_openai()

    def _make_openai(self) -> Any:
        try:
            import openai
        except ImportError as error:  # pragma: no cover - the llm extra is part of the tests
            raise MissingDependencyError("openai", "llm") from error
        # retries are ours (counted, logged, backoff we control), so the package makes none
        return openai.OpenAI(base_url=self.settings.base_url, api_key=self.settings.key(),
                             timeout=self.settings.timeout, max_retries=0)

    @property
    def mode(self) -> str:
        """The structured-output mode in use (it can fall back during a run)."""
        return self._mode

    def drain_calls(self) -> list[dict[str, Any]]:
        """Call records not handed out yet (the agent logs them with each step)."""
        with self._lock:
            fresh = self.calls[self._drained:]
            self._drained = len(self.calls)
        return [c.to_dict() for c in fresh]

    # ------------------------------------------------------------------ the question
    def complete(self, messages: Messages, schema: type[T], *, purpose: str,
                 check: Callable[[T], None] | None = None) -> T:
        """Ask until a reply validates against ``schema`` and passes ``check``.

        ``check`` raises :class:`ReplyRejected` with a reason the model can act on."""
        record = CallRecord(purpose=purpose, model=self.settings.model,
                            images=_count_images(messages))
        with self._lock:
            self.calls.append(record)
        conversation = list(messages)
        attempts: list[tuple[str, str]] = []
        try:
            for _ in range(self.settings.repairs + 1):
                reply = self._ask(conversation, schema, purpose, record)
                record.replies += 1
                try:
                    value = parse_reply(reply.content, schema)
                    if check is not None:
                        check(value)
                    return value
                except ValueError as error:  # ReplyRejected is a ValueError too
                    reason = str(error)
                    attempts.append((reply.content, reason))
                    record.rejected.append(reason)
                    log.info("%s reply refused: %s", purpose, reason)
                    conversation = [*conversation, {"role": "assistant", "content": reply.content},
                                    {"role": "user", "content": _repair_prompt(reason)}]
            record.error = f"no acceptable reply in {len(attempts)} tries: {attempts[-1][1]}"
            raise ModelReplyError(f"the {purpose} model ({self.settings.model}) gave no "
                                  f"acceptable reply in {len(attempts)} tries; last: "
                                  f"{attempts[-1][1]}", attempts)
        except ModelError as error:
            record.error = record.error or redact(str(error), self.settings)
            raise
        finally:
            # the server's answering time, summed; the same figure when a replay answers
            record.latency_s = round(record.latency_s, 6)
            record.cost_usd = self._cost(record)

    def _cost(self, record: CallRecord) -> float | None:
        price = self.settings.price()
        if price is None:
            return None
        if record.source == "cache":
            return 0.0  # already paid for
        return round((record.prompt_tokens * price.input
                      + record.completion_tokens * price.output) / 1e6, 8)

    # --------------------------------------------------------------- one reply
    def _ask(self, messages: Messages, schema: type[BaseModel], purpose: str,
             record: CallRecord) -> _Reply:
        """One reply, falling back to a simpler response format if the server refuses one."""
        while True:
            mode = self._mode
            body = self._body(messages, schema, mode)
            try:
                reply = self._answer(body, purpose, record)
            except _FormatRefused:
                if self._downgrade(mode):
                    continue
                raise ModelError(f"{self.settings.base_url} refused the request even without a "
                                 "response format") from None
            record.response_format = mode
            record.prompt_tokens += reply.prompt_tokens
            record.completion_tokens += reply.completion_tokens
            record.latency_s += reply.latency
            record.requests += reply.requests
            if reply.source != "server":
                record.source = reply.source
            return reply

    def _downgrade(self, mode: str) -> bool:
        if self.settings.structured != "auto" or mode == MODES[-1]:
            return False
        with self._lock:
            if self._mode == mode:
                self._mode = MODES[MODES.index(mode) + 1]
                log.warning("%s refused response format %s; using %s", self.settings.base_url,
                            mode, self._mode)
        if self._recorder is not None:
            self._recorder.save_meta(structured=self._mode)
        return True

    def _body(self, messages: Messages, schema: type[BaseModel], mode: str) -> dict[str, Any]:
        if mode != "json_schema":
            messages = _with_schema_note(messages, schema)
        body: dict[str, Any] = {"model": self.settings.model, "messages": messages,
                                "temperature": self.settings.temperature,
                                "max_tokens": self.settings.max_tokens}
        fmt = response_format(mode, schema)
        if fmt is not None:
            body["response_format"] = fmt
        return body

    def _answer(self, body: dict[str, Any], purpose: str, record: CallRecord) -> _Reply:
        key = request_key(body)
        if self._replayer is not None:
            entry = self._replayer.take(key, purpose)
            return _reply_of(entry["response"], entry["latency_s"], "replay", body,
                             entry.get("requests", 1))
        if self._cache is not None and (hit := self._cache.get(key)) is not None:
            return _reply_of(hit["response"], 0.0, "cache", body, 0)
        response, latency, tries = self._send_with_retries(body, record)
        if self._recorder is not None:
            if not (self._recorder.folder / "meta.json").exists():
                self._recorder.save_meta(model=self.settings.model, structured=self._mode)
            self._recorder.save(key, body, response, latency, tries)
        if self._cache is not None:
            self._cache.put(key, response, latency)
        return _reply_of(response, latency, "server", body, tries)

    # ------------------------------------------------------------------- HTTP
    def _send_with_retries(self, body: dict[str, Any],
                           record: CallRecord) -> tuple[dict[str, Any], float, int]:
        """(response, seconds the answer took, HTTP requests sent); requests that got no
        answer are counted on the record directly."""
        import openai

        retryable = (openai.RateLimitError, openai.InternalServerError, openai.APITimeoutError,
                     openai.APIConnectionError)
        settings = self.settings
        last: Exception | None = None
        for attempt in range(settings.retries + 1):
            if attempt:
                wait = min(settings.max_backoff, settings.backoff * 2 ** (attempt - 1))
                log.warning("model request failed (%s); retry %d of %d in %.2f s",
                            _short(last, settings), attempt, settings.retries, wait)
                time.sleep(wait)
            begin = time.perf_counter()
            try:
                response = self._openai.chat.completions.create(**body)
            except retryable as error:
                last = error
                continue
            except openai.APIStatusError as error:
                record.requests += attempt + 1
                raise self._status_error(error, body) from None
            return response.model_dump(mode="json"), time.perf_counter() - begin, attempt + 1
        record.requests += settings.retries + 1
        raise ModelUnavailableError(
            f"{settings.model} at {settings.base_url} did not answer after "
            f"{settings.retries + 1} {'try' if settings.retries == 0 else 'tries'}: "
            f"{_short(last, settings)}")

    def _status_error(self, error: Any, body: dict[str, Any]) -> Exception:
        status = getattr(error, "status_code", 0)
        message = _short(error, self.settings)
        if status in (400, 422) and "response_format" in body and \
                self.settings.structured == "auto":
            return _FormatRefused(message)
        if status in (401, 403):
            return ModelConfigError(f"{self.settings.base_url} refused the API key ({status}): "
                                    "check OPENAI_API_KEY")
        if status == 404:
            return ModelConfigError(f"{self.settings.base_url} does not serve model "
                                    f"{self.settings.model!r} ({message})")
        return ModelError(f"{self.settings.base_url} rejected the request: {message}")


class _FormatRefused(Exception):
    """The server answered 400/422 to a response format it does not support."""


def _reply_of(response: dict[str, Any], latency: float, source: str, body: dict[str, Any],
              requests: int) -> _Reply:
    choices = response.get("choices") or []
    message = (choices[0].get("message") or {}) if choices else {}
    content = message.get("content") or ""
    usage = response.get("usage") or {}
    # a server that reports no usage (some local ones) gets the offline estimate
    prompt = usage.get("prompt_tokens") or message_tokens(body["messages"])
    completion = usage.get("completion_tokens") or text_tokens(content)
    return _Reply(content, int(prompt), int(completion), latency, source, requests)


def _count_images(messages: Messages) -> int:
    return sum(1 for m in messages if isinstance(m.get("content"), list)
               for p in m["content"] if p.get("type") == "image_url")


def _with_schema_note(messages: Messages, schema: type[BaseModel]) -> Messages:
    """The schema in the system prompt (some chat templates allow only one system message)."""
    note = schema_note(schema)
    out = [dict(m) for m in messages]
    for message in out:
        if message.get("role") == "system" and isinstance(message.get("content"), str):
            message["content"] = f"{message['content']}\n\n{note}"
            return out
    return [{"role": "system", "content": note}, *out]


def _repair_prompt(reason: str) -> str:
    return (f"Your reply was not accepted: {reason}\nAnswer again with one JSON object that "
            "follows the schema and chooses one of the options offered.")


def _short(error: Exception | None, settings: ModelSettings) -> str:
    if error is None:
        return "no error"
    return redact(f"{type(error).__name__}: {error}", settings)[:300]


__all__ = ["CallRecord", "ModelClient", "ReplyRejected"]
