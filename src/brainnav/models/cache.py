"""Cache: a request seen before is answered from disk and not paid again.

The folder holds one ``<key>.json`` per request (``{"response": ..., "latency_s": ...}``), keyed
like recordings. A hit is a reply from source ``cache``: no request, no latency, cost 0.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from brainnav.models.base import Model, Reply, Request, Wrapper
from brainnav.models.wire import OpenAIWire, request_key


class Cache(Wrapper):
    def __init__(self, inner: Model, folder: Path, wire: OpenAIWire) -> None:
        super().__init__(inner)
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.wire = wire

    def complete(self, request: Request) -> Reply:
        body = self.wire.body(request)
        key = request_key(body)
        entry = self._get(key)
        if entry is not None:
            reply = self.wire.reply(entry["response"], body, latency_s=0.0, requests=0,
                                    source="cache")
            request.trace.answered(request, reply)
            return reply
        reply = self.inner.complete(request)
        self._put(key, dict(reply.response), reply.latency_s)
        return reply

    def _get(self, key: str) -> dict[str, Any] | None:
        path = self.folder / f"{key}.json"
        if not path.is_file():
            return None
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError:
            return None  # a torn write from a killed run: ask the server again
        return entry if isinstance(entry, dict) and "response" in entry else None

    def _put(self, key: str, response: dict[str, Any], latency: float) -> None:
        path = self.folder / f"{key}.json"
        partial = path.with_suffix(f".{id(response)}.tmp")  # one per writer thread
        partial.write_text(json.dumps({"response": response, "latency_s": latency}),
                           encoding="utf-8")
        partial.replace(path)  # atomic: a reader never sees half a file


__all__ = ["Cache"]
