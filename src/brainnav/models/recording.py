"""Record, replay and cache model calls, keyed by the content of the request.

A recording folder holds ``calls.jsonl`` (one line per answered request: key, request body,
response, latency) and ``meta.json`` (the model and the structured-output mode that the server
accepted). The request body carries no API key: keys travel in a header the client adds.
A cache folder holds one ``<key>.json`` per request, so a request seen before is not paid again.
"""

from __future__ import annotations

import hashlib
import json
import threading
from collections import deque
from pathlib import Path
from typing import Any

from brainnav.errors import ModelUnavailableError

CALLS = "calls.jsonl"
META = "meta.json"


def request_key(body: dict[str, Any]) -> str:
    """A digest of everything that decides the answer (model, messages, format, sampling)."""
    canonical = json.dumps(body, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:32]


class Recorder:
    """Appends every answered request to ``DIR/calls.jsonl``."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()

    def save(self, key: str, body: dict[str, Any], response: dict[str, Any],
             latency: float, requests: int = 1) -> None:
        line = json.dumps({"key": key, "request": body, "response": response,
                           "latency_s": latency, "requests": requests}, ensure_ascii=False)
        with self._lock, (self.folder / CALLS).open("a", encoding="utf-8") as out:
            out.write(line + "\n")

    def save_meta(self, **fields: Any) -> None:
        with self._lock:
            path = self.folder / META
            meta = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
            meta.update(fields)
            path.write_text(json.dumps(meta, indent=1), encoding="utf-8")


class Replayer:
    """Answers requests from a recording; the same request twice gets its answers in order."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        path = self.folder / CALLS
        if not path.is_file():
            raise ModelUnavailableError(f"{self.folder} holds no recording ({CALLS} missing)")
        self._answers: dict[str, deque[dict[str, Any]]] = {}
        for line in path.read_text(encoding="utf-8").splitlines():
            if line.strip():
                entry = json.loads(line)
                self._answers.setdefault(entry["key"], deque()).append(entry)
        meta = self.folder / META
        self.meta: dict[str, Any] = (json.loads(meta.read_text(encoding="utf-8"))
                                     if meta.is_file() else {})
        self._lock = threading.Lock()

    def take(self, key: str, purpose: str) -> dict[str, Any]:
        with self._lock:
            queue = self._answers.get(key)
            if not queue:
                raise ModelUnavailableError(
                    f"the recording in {self.folder} holds no answer to this {purpose} request "
                    f"(key {key}): the episode diverged from the recorded one")
            return queue.popleft()


class Cache:
    """One file per request key; a hit costs nothing."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def get(self, key: str) -> dict[str, Any] | None:
        path = self.folder / f"{key}.json"
        if not path.is_file():
            return None
        try:
            entry: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError:
            return None  # a torn write from a killed run: ask the server again
        return entry

    def put(self, key: str, response: dict[str, Any], latency: float) -> None:
        path = self.folder / f"{key}.json"
        partial = path.with_suffix(".tmp")
        partial.write_text(json.dumps({"response": response, "latency_s": latency}),
                           encoding="utf-8")
        partial.replace(path)  # atomic: a reader never sees half a file
