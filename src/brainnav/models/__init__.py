"""Model clients for any OpenAI-compatible endpoint, prompts, record/replay, a scripted server.

Nothing here opens a connection at import time; ``openai`` is imported when a client is built.
"""

from __future__ import annotations

from typing import Any

from brainnav.models.client import CallRecord, ModelClient
from brainnav.models.config import ModelSettings, load_settings, redact
from brainnav.models.structured import ReplyRejected

#: Where ``brainnav run`` puts the model options in ``RunOptions.extras``.
EXTRAS_KEY = "model"


def client_for(extras: Any, role: str) -> ModelClient:
    """A client for one role (perception, decision) from ``RunOptions.extras``."""
    overrides = dict((extras or {}).get(EXTRAS_KEY, {}))
    config = overrides.pop("config", None)
    return ModelClient(load_settings(role, overrides, config))


__all__ = ["EXTRAS_KEY", "CallRecord", "ModelClient", "ModelSettings", "ReplyRejected",
           "client_for", "load_settings", "redact"]
