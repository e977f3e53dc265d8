"""Structured replies: the response formats to ask for, and turning a reply into a model."""

from __future__ import annotations

import json
import re
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

T = TypeVar("T", bound=BaseModel)

#: Fallback order when a server refuses a response format.
MODES = ("json_schema", "json_object", "text")
_FENCE = re.compile(r"```(?:json)?\s*(\{.*?\})\s*```", re.DOTALL)


class ReplyRejected(ValueError):
    """A reply that parsed but is not acceptable (an unknown place, a blocked way).

    The message is sent back to the model as the reason, so it must say what to do instead."""


def response_format(mode: str, schema: type[BaseModel]) -> dict[str, Any] | None:
    if mode == "json_schema":
        return {"type": "json_schema",
                "json_schema": {"name": schema.__name__, "schema": schema.model_json_schema(),
                                "strict": False}}
    if mode == "json_object":
        return {"type": "json_object"}
    return None


def schema_note(schema: type[BaseModel]) -> str:
    """What the prompt says when the schema cannot travel in the response format."""
    return ("Reply with exactly one JSON object, and nothing else, that follows this JSON "
            "schema:\n" + json.dumps(schema.model_json_schema(), separators=(",", ":")))


def extract_json(text: str) -> Any:
    """The JSON object in a reply: the whole text, a ```json fence, or the outermost braces."""
    stripped = text.strip()
    try:
        return json.loads(stripped)
    except json.JSONDecodeError:
        pass
    fence = _FENCE.search(stripped)
    if fence:
        return json.loads(fence.group(1))
    start, end = stripped.find("{"), stripped.rfind("}")
    if start == -1 or end <= start:
        raise ValueError("the reply holds no JSON object")
    return json.loads(stripped[start:end + 1])


def parse_reply(text: str, schema: type[T]) -> T:
    """The reply as a validated model; ValueError with a short reason otherwise."""
    try:
        data = extract_json(text)
    except (json.JSONDecodeError, ValueError) as error:
        raise ValueError(f"the reply is not valid JSON ({error})") from None
    try:
        return schema.model_validate(data)
    except ValidationError as error:
        raise ValueError(describe_validation(error)) from None


def describe_validation(error: ValidationError) -> str:
    """Pydantic's errors as short lines a model can act on."""
    lines = []
    for item in error.errors()[:8]:
        where = ".".join(str(p) for p in item["loc"]) or "the object"
        lines.append(f"{where}: {item['msg']}")
    return "the reply breaks the schema: " + "; ".join(lines)
