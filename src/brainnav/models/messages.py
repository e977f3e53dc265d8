"""Chat messages as typed values: text parts and inline images with the caller's label.

The OpenAI request shape (``{"role": ..., "content": str | [parts]}``) is produced only when a
request goes on the wire (:meth:`Message.to_openai`), so the label an image carries (``front``,
``place 7``) never reaches the server but does reach the call record.
"""

from __future__ import annotations

import base64
import binascii
import io
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, cast

from PIL import Image as PILImage

Role = Literal["system", "user", "assistant"]
ROLES: tuple[Role, ...] = ("system", "user", "assistant")
_DATA_URL = "data:image/"


@dataclass(frozen=True, slots=True)
class Text:
    text: str


@dataclass(frozen=True, slots=True)
class Image:
    """An image sent inline as a base64 data URL: nothing is ever uploaded anywhere."""

    url: str
    detail: str = "low"
    label: str = ""  # the caller's name for it ("front"); the record says "image-N" if empty

    def __post_init__(self) -> None:
        if not self.url.startswith(_DATA_URL):
            raise ValueError("images travel inline as data:image/...;base64 URLs; got "
                             f"{self.url[:40]!r}")

    def data(self) -> bytes:
        """The encoded image (JPEG, PNG) inside the URL; b"" when it is not valid base64."""
        try:
            return base64.b64decode(self.url.split(",", 1)[1], validate=False)
        except (IndexError, binascii.Error, ValueError):
            return b""

    def size(self) -> tuple[int, int]:
        """Pixel size (0, 0 when the bytes are not an image PIL can read)."""
        try:
            with PILImage.open(io.BytesIO(self.data())) as image:
                return image.size
        except (OSError, ValueError):
            return 0, 0


Part = Text | Image


@dataclass(frozen=True, slots=True)
class Message:
    role: Role
    content: str | tuple[Part, ...]

    @classmethod
    def system(cls, text: str) -> Message:
        return cls("system", text)

    @classmethod
    def user(cls, content: str | Iterable[Part]) -> Message:
        return cls("user", content if isinstance(content, str) else tuple(content))

    @classmethod
    def assistant(cls, text: str) -> Message:
        return cls("assistant", text)

    def text(self) -> str:
        """Every text part, one per line (images are left out)."""
        if isinstance(self.content, str):
            return self.content
        return "\n".join(p.text for p in self.content if isinstance(p, Text))

    def images(self) -> tuple[Image, ...]:
        if isinstance(self.content, str):
            return ()
        return tuple(p for p in self.content if isinstance(p, Image))

    def to_openai(self) -> dict[str, Any]:
        if isinstance(self.content, str):
            return {"role": self.role, "content": self.content}
        return {"role": self.role, "content": [_part_to_openai(p) for p in self.content]}


def _part_to_openai(part: Part) -> dict[str, Any]:
    if isinstance(part, Text):
        return {"type": "text", "text": part.text}
    return {"type": "image_url", "image_url": {"url": part.url, "detail": part.detail}}


def _part_of(value: Part | Mapping[str, Any]) -> Part:
    if isinstance(value, Text | Image):
        return value
    kind = value.get("type")
    if kind == "text":
        return Text(str(value.get("text", "")))
    if kind == "image_url":
        image = value.get("image_url") or {}
        return Image(str(image.get("url", "")), str(image.get("detail", "auto")),
                     str(value.get("label", "")))
    raise ValueError(f"unknown message part type {kind!r}; use text or image_url")


MessageLike = Message | Mapping[str, Any]


def to_message(value: MessageLike) -> Message:
    """A :class:`Message` from itself or from the OpenAI dict shape (parts may be typed)."""
    if isinstance(value, Message):
        return value
    role = value.get("role")
    if role not in ROLES:
        raise ValueError(f"message role must be one of {', '.join(ROLES)}; got {role!r}")
    content = value.get("content") or ""
    if isinstance(content, str):
        return Message(cast(Role, role), content)
    return Message(cast(Role, role), tuple(_part_of(p) for p in content))


def to_messages(values: Sequence[MessageLike]) -> tuple[Message, ...]:
    return tuple(to_message(v) for v in values)


def render_prompt(messages: Sequence[Message]) -> str:
    """The text sent, as a person reads it: a ``[role]`` line before each message."""
    return "\n\n".join(f"[{m.role}]\n{m.text()}" for m in messages)


def all_images(messages: Sequence[Message]) -> list[Image]:
    return [image for m in messages for image in m.images()]


__all__ = ["Image", "Message", "MessageLike", "Part", "Role", "Text", "all_images",
           "render_prompt", "to_message", "to_messages"]
