"""Record and Replay: keep every answered request in a folder, and answer from it later.

A recording folder holds ``calls.jsonl``, one line per answered request::

    {"key": ..., "request": {body}, "response": {OpenAI-shaped JSON}, "latency_s": 0.41,
     "requests": 2}

and ``meta.json`` (``model``, ``structured``: the response format the server accepted, and
``version``). Keys are digests of the request body (:func:`~brainnav.models.wire.request_key`),
which never holds the API key (keys travel in a header). Recordings written before ``version``
existed (version 1) have the same lines and are read the same way.

Record sits above the cache and the retries, so one line is one answer however many requests
it took, and a replay repeats that figure. A replay answers the same request twice with its
recorded answers in order; a request the recording does not hold means the episode diverged.
"""

from __future__ import annotations

import json
import threading
from collections import deque
from pathlib import Path
from typing import Any

from brainnav.errors import ModelUnavailableError
from brainnav.models.base import Model, Reply, Request, Wrapper
from brainnav.models.wire import OpenAIWire, request_key

CALLS = "calls.jsonl"
META = "meta.json"
VERSION = 2  # 2: meta.json says its version; the lines are those of 1


class Record(Wrapper):
    """Appends every answer of ``inner`` to ``folder/calls.jsonl``."""

    def __init__(self, inner: Model, folder: Path, wire: OpenAIWire) -> None:
        super().__init__(inner)
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.wire = wire
        self._lock = threading.Lock()
        self._structured: str | None = None  # the format meta.json says, once written

    def complete(self, request: Request) -> Reply:
        reply = self.inner.complete(request)
        body = self.wire.body(request)
        line = json.dumps({"key": request_key(body), "request": body,
                           "response": dict(reply.response), "latency_s": reply.latency_s,
                           "requests": reply.requests}, ensure_ascii=False)
        with self._lock:
            with (self.folder / CALLS).open("a", encoding="utf-8") as out:
                out.write(line + "\n")
            # a replay starts in the format the server accepted (refusals are not recorded)
            mode = request.response_format if request.schema is not None else None
            if mode is not None and mode != self._structured:
                self._save_meta(model=self.wire.model, structured=mode, version=VERSION)
                self._structured = mode
        return reply

    def _save_meta(self, **fields: Any) -> None:
        path = self.folder / META
        meta = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
        meta.update(fields)
        path.write_text(json.dumps(meta, indent=1), encoding="utf-8")


class Replay:
    """A Model that answers from a recording (no server, no key)."""

    def __init__(self, folder: Path, wire: OpenAIWire) -> None:
        self.folder = Path(folder)
        self.wire = wire
        path = self.folder / CALLS
        if not path.is_file():
            raise ModelUnavailableError(f"{self.folder} holds no recording ({CALLS} missing)")
        self._answers: dict[str, deque[dict[str, Any]]] = {}
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if not line.strip():
                continue
            try:
                entry = json.loads(line)
                self._answers.setdefault(str(entry["key"]), deque()).append(entry)
            except (json.JSONDecodeError, KeyError, TypeError):
                raise ModelUnavailableError(f"{path}:{number} is not a recorded call") from None
        meta = self.folder / META
        self.meta: dict[str, Any] = (json.loads(meta.read_text(encoding="utf-8"))
                                     if meta.is_file() else {})
        if int(self.meta.get("version", 1)) > VERSION:
            raise ModelUnavailableError(
                f"{self.folder} is a version {self.meta['version']} recording; this brainnav "
                f"reads up to version {VERSION}")
        self._lock = threading.Lock()

    def complete(self, request: Request) -> Reply:
        body = self.wire.body(request)
        key = request_key(body)
        with self._lock:
            queue = self._answers.get(key)
            if not queue:
                raise ModelUnavailableError(
                    f"the recording in {self.folder} holds no answer to this {request.purpose} "
                    f"request (key {key}): the episode diverged from the recorded one")
            entry = queue.popleft()
        reply = self.wire.reply(entry["response"], body, latency_s=float(entry["latency_s"]),
                                requests=int(entry.get("requests", 1)), source="replay")
        request.trace.answered(request, reply)
        return reply


__all__ = ["CALLS", "META", "VERSION", "Record", "Replay", "request_key"]
