"""``brainnav models check``: one small request that tells whether an endpoint will do."""

from __future__ import annotations

import time

import numpy as np
from pydantic import BaseModel

from brainnav.errors import ModelError
from brainnav.models.client import ModelClient
from brainnav.models.config import ModelSettings, redact
from brainnav.models.images import encode_image, image_part, text_part
from brainnav.models.messages import Message, Part


class CheckReply(BaseModel):
    colour: str


def _probe_image() -> np.ndarray:
    image = np.zeros((32, 32, 3), dtype=np.uint8)
    image[..., 2] = 220  # plain blue: any vision model names it
    return image


def _messages(with_image: bool, settings: ModelSettings) -> list[Message]:
    parts: list[Part] = [text_part(
        "What colour is this image? Answer in JSON: {\"colour\": \"...\"}" if with_image else
        "Name the colour of a clear daytime sky. Answer in JSON: {\"colour\": \"...\"}")]
    if with_image:
        parts.append(image_part(encode_image(_probe_image(), 32, 32, settings.image_quality),
                                settings.image_detail, "probe"))
    return [Message.system("You answer in JSON."), Message.user(parts)]


def _probe(settings: ModelSettings, with_image: bool, mode: str) -> tuple[bool, float, str]:
    """(worked, seconds, what came back) for one request, with no retries or repairs."""
    probe = settings.model_copy(update={"structured": mode, "retries": 0, "repairs": 0,
                                        "record_dir": None, "replay_dir": None,
                                        "cache_dir": None})
    client = ModelClient(probe)
    begin = time.perf_counter()
    try:
        reply = client.complete(_messages(with_image, probe), CheckReply, purpose="check")
    except ModelError as error:
        return False, time.perf_counter() - begin, redact(str(error), settings)[:200]
    return True, time.perf_counter() - begin, reply.colour


def check_endpoint(settings: ModelSettings) -> dict[str, str]:
    """Model, latency, and whether images and JSON-schema output work."""
    ok, latency, said = _probe(settings, with_image=True, mode="json_schema")
    report = {"endpoint": settings.base_url, "model": settings.model,
              "latency": f"{latency:.3f} s", "answer": "ok" if ok else "failed"}
    if ok:
        return {**report, "images": f"yes (it saw: {said})", "json schema": "yes"}
    # does it answer at all? then tell the two features apart with one request each
    answers, _, base_said = _probe(settings, with_image=False, mode="text")
    if not answers:
        return {**report, "images": "unknown", "json schema": "unknown", "error": base_said}
    images, _, image_said = _probe(settings, with_image=True, mode="text")
    schema, _, _ = _probe(settings, with_image=False, mode="json_schema")
    report["answer"] = "ok"
    report["images"] = f"yes (it saw: {image_said})" if images else f"no ({image_said})"
    report["json schema"] = "yes" if schema else "no (JSON mode or text will be used)"
    return report
