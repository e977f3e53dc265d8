"""The bottom of the stack: one HTTP request to an OpenAI-compatible chat endpoint.

It makes exactly one request per :meth:`OpenAIModel.complete` (the ``openai`` package's own
retries are off: the :class:`~brainnav.models.retry.Retry` layer counts, logs and spaces them),
and turns each failure into a typed error: :class:`TransientError` for what may work if sent
again, :class:`FormatRefused` for a refused response format, ``ModelConfigError`` for a bad key
or model, ``ModelError`` for the rest. The API key comes from the settings (the environment,
see :mod:`brainnav.models.config`) and travels only in the ``Authorization`` header.
"""

from __future__ import annotations

import email.utils
import json
import logging
import time
from datetime import UTC, datetime
from typing import Any

from brainnav.errors import (
    MissingDependencyError,
    ModelConfigError,
    ModelEndpointError,
    ModelError,
)
from brainnav.models.base import FormatRefused, Reply, Request, TransientError
from brainnav.models.config import ModelSettings, redact
from brainnav.models.wire import OpenAIWire

log = logging.getLogger(__name__)
#: Statuses that may succeed when sent again (as the openai package itself treats them).
TRANSIENT_STATUS = frozenset({408, 409, 429})
_SNIPPET = 300  # characters of an error body kept in a message


class OpenAIModel:
    """Talks to one OpenAI-compatible endpoint. Thread-safe (the openai client is)."""

    def __init__(self, settings: ModelSettings) -> None:
        self.settings = settings
        self.wire = OpenAIWire(settings.model, settings.temperature, settings.max_tokens)
        self.where = f"{settings.model} at {settings.base_url}"
        try:
            import openai
        except ImportError as error:  # pragma: no cover - the llm extra is part of the tests
            raise MissingDependencyError("openai", "llm") from error
        self._openai = openai
        self._client = openai.OpenAI(base_url=settings.base_url, api_key=settings.key(),
                                     timeout=settings.timeout, max_retries=0)

    def complete(self, request: Request) -> Reply:
        body = self.wire.body(request)
        begin = time.perf_counter()
        try:
            raw = self._client.chat.completions.with_raw_response.create(**body)
        except self._openai.APIConnectionError as error:  # timeouts are connection errors
            request.trace.unanswered()
            raise TransientError(self.where, self._short(error)) from None
        except self._openai.APIStatusError as error:
            request.trace.unanswered()
            raise self._status_error(error, body) from None
        except self._openai.OpenAIError as error:  # anything else the package may raise
            request.trace.unanswered()
            raise ModelError(f"{self.where}: {self._short(error)}") from None
        latency = time.perf_counter() - begin
        response = self._json(raw.http_response.text, raw.headers.get("content-type", ""),
                              request)
        reply = self.wire.reply(response, body, latency_s=latency)
        request.trace.answered(request, reply)
        return reply

    def _json(self, text: str, content_type: str, request: Request) -> dict[str, Any]:
        """The response body as JSON; an HTML page (a proxy, a web UI at the wrong URL) or a
        non-object is an error that says where to look, never an AttributeError later."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError:
            data = None
        if not isinstance(data, dict):
            request.trace.unanswered()
            kind = "an HTML page" if "html" in content_type or text.lstrip()[:1] == "<" \
                else f"a body that is not a JSON object ({content_type or 'no content type'})"
            raise ModelEndpointError(
                f"{self.settings.base_url} answered with {kind} instead of a chat completion: "
                "is the base URL right (it usually ends in /v1)? "
                f"It said: {redact(text[:_SNIPPET], self.settings)!r}")
        return data

    def _status_error(self, error: Any, body: dict[str, Any]) -> Exception:
        status = int(getattr(error, "status_code", 0))
        message = self._short(error)
        if status in TRANSIENT_STATUS or status >= 500:
            return TransientError(self.where, message, retry_after(error))
        if status in (400, 422) and "response_format" in body:
            return FormatRefused(f"{self.settings.base_url} rejected the request: {message}")
        if status in (401, 403):
            return ModelConfigError(f"{self.settings.base_url} refused the API key ({status}): "
                                    "check OPENAI_API_KEY")
        if status == 404:
            return ModelConfigError(f"{self.settings.base_url} does not serve model "
                                    f"{self.settings.model!r} ({message})")
        return ModelError(f"{self.settings.base_url} rejected the request: {message}")

    def _short(self, error: Exception) -> str:
        return redact(f"{type(error).__name__}: {error}", self.settings)[:_SNIPPET]


def retry_after(error: Any, now: datetime | None = None) -> float | None:
    """Seconds the server asked to wait (``Retry-After-Ms``, ``Retry-After`` as seconds or as
    an HTTP date), or None."""
    headers = getattr(getattr(error, "response", None), "headers", None) or {}
    millis = headers.get("retry-after-ms")
    if millis is not None:
        try:
            return max(0.0, float(millis) / 1000)
        except ValueError:
            pass
    value = headers.get("retry-after")
    if value is None:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    if when.tzinfo is None:
        when = when.replace(tzinfo=UTC)
    return max(0.0, (when - (now or datetime.now(UTC))).total_seconds())


__all__ = ["TRANSIENT_STATUS", "OpenAIModel", "retry_after"]
