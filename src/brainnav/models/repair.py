"""Repair: validate a reply against the request's schema and check; on failure say why and ask
again (instructor-style), up to ``repairs`` times, then raise one ``ModelReplyError`` that
carries every attempt.

The refused reply goes back as the assistant's message so the model sees what it said, but
only its first :data:`ECHO_LIMIT` characters: a runaway reply must not double the next prompt.
"""

from __future__ import annotations

import logging
from dataclasses import replace

from pydantic import BaseModel

from brainnav.errors import ModelReplyError
from brainnav.models.base import Check, Model, Reply, Request, Wrapper
from brainnav.models.messages import Message
from brainnav.models.structured import parse_reply

log = logging.getLogger(__name__)
ECHO_LIMIT = 4000


class Repair(Wrapper):
    def __init__(self, inner: Model, repairs: int = 2) -> None:
        super().__init__(inner)
        self.repairs = repairs

    def complete(self, request: Request) -> Reply:
        if request.schema is None:
            return self.inner.complete(request)
        conversation = request
        attempts: list[tuple[str, str]] = []
        model = ""
        for _ in range(self.repairs + 1):
            reply = self.inner.complete(conversation)
            model = reply.model or model
            request.trace.replies += 1
            try:
                value = validate(reply.text, request.schema, request.check)
            except ValueError as error:  # ReplyRejected is a ValueError too
                reason = str(error)
                attempts.append((reply.text, reason))
                request.trace.rejected.append(reason)
                log.info("%s reply refused: %s", request.purpose, reason)
                conversation = conversation.followed_by(*repair_messages(reply.text, reason))
                continue
            return replace(reply, value=value)
        named = f" ({model})" if model else ""
        raise ModelReplyError(f"the {request.purpose} model{named} gave no acceptable reply in "
                              f"{len(attempts)} tries; last: {attempts[-1][1]}", attempts)


def validate(text: str, schema: type[BaseModel], check: Check | None) -> BaseModel:
    """The reply as a validated model that passed ``check``; ValueError with the reason."""
    if not text.strip():
        raise ValueError("the reply is empty")
    value = parse_reply(text, schema)
    if check is not None:
        check(value)
    return value


def repair_messages(text: str, reason: str) -> tuple[Message, ...]:
    """What goes back after a refused reply: the reply (shortened) and why it was refused."""
    ask = Message.user(f"Your reply was not accepted: {reason}\nAnswer again with one JSON "
                       "object that follows the schema and chooses one of the options offered.")
    if not text.strip():
        return (ask,)  # an empty assistant turn confuses some chat templates
    return (Message.assistant(truncate(text, ECHO_LIMIT)), ask)


def truncate(text: str, limit: int) -> str:
    """``text`` cut to ``limit`` characters, saying how much was left out."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}\n[... {len(text) - limit} more characters cut]"


__all__ = ["ECHO_LIMIT", "Repair", "repair_messages", "truncate", "validate"]
