"""Model settings: defaults < brainnav config file < environment < command line.

The config file is TOML or YAML, found at ``$BRAINNAV_CONFIG``, else
``<user config dir>/brainnav/config.toml`` (or ``config.yaml`` / ``config.yml``); a path given
on the command line (``--model-config``) wins over both. Its ``[model]`` table holds the
settings below; ``[model.perception]`` and ``[model.decision]`` override them for one role
(a vision model for the views, a cheaper text model for decisions), and ``[model.prices]``
maps a model name to its price in dollars per million input and output tokens.

The API key is read from ``OPENAI_API_KEY`` (or the file, though the environment is the better
place). It never appears in a repr, a log line or a recording: see :func:`redact`.
"""

from __future__ import annotations

import os
import sys
import tomllib
from pathlib import Path
from typing import Any, Literal
from urllib.parse import urlsplit

import yaml
from pydantic import BaseModel, ConfigDict, Field, SecretStr, ValidationError, field_validator

from brainnav.errors import ModelConfigError

OPENAI_BASE_URL = "https://api.openai.com/v1"
Detail = Literal["low", "high", "auto"]
Structured = Literal["auto", "json_schema", "json_object", "text"]
ROLES = ("perception", "decision")


class Price(BaseModel):
    """Dollars per million tokens."""

    model_config = ConfigDict(extra="forbid")
    input: float = Field(ge=0)
    output: float = Field(ge=0)


#: Published list prices when this was written; override them in the config file. The
#: scripted server's and the fake model's name costs nothing (a dry run is free, not unknown).
DEFAULT_PRICES: dict[str, Price] = {
    "gpt-4o": Price(input=2.5, output=10.0),
    "gpt-4o-mini": Price(input=0.15, output=0.6),
    "scripted": Price(input=0.0, output=0.0),
}


class ModelSettings(BaseModel):
    """Everything :func:`~brainnav.models.client.build_model` needs to stack a client."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    base_url: str = OPENAI_BASE_URL
    model: str = "gpt-4o"
    api_key: SecretStr | None = None
    timeout: float = Field(default=60.0, gt=0)  # seconds per request
    retries: int = Field(default=4, ge=0)  # on 429, 5xx, timeouts and lost connections
    backoff: float = Field(default=1.0, ge=0)  # first wait; doubles each retry
    max_backoff: float = Field(default=30.0, ge=0)
    repairs: int = Field(default=2, ge=0)  # re-asks after a reply that breaks the schema
    temperature: float = Field(default=0.0, ge=0, le=2)
    max_tokens: int = Field(default=1024, ge=16)
    structured: Structured = "auto"
    image_width: int = Field(default=512, ge=8)  # images are shrunk to fit, never enlarged
    image_height: int = Field(default=384, ge=8)
    image_quality: int = Field(default=80, ge=10, le=95)  # JPEG
    image_detail: Detail = "low"
    per_view: bool = False  # perception: one call per view, in parallel
    record_dir: Path | None = None
    replay_dir: Path | None = None
    cache_dir: Path | None = None
    prices: dict[str, Price] = Field(default_factory=lambda: dict(DEFAULT_PRICES))

    @field_validator("base_url")
    @classmethod
    def _http_url(cls, value: str) -> str:
        # refused here, before any episode starts, not after five retries against nothing
        parts = urlsplit(value.strip())
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise ValueError("base_url must be an http:// or https:// address such as "
                             "http://127.0.0.1:8000/v1")
        return value.strip()

    def price(self) -> Price | None:
        return self.prices.get(self.model)

    def key(self) -> str:
        """The API key to send; a local server needs none, the OpenAI service does."""
        if self.api_key is not None and self.api_key.get_secret_value():
            return self.api_key.get_secret_value()
        if self.base_url.rstrip("/") == OPENAI_BASE_URL:
            raise ModelConfigError(
                "no API key for the OpenAI endpoint: export OPENAI_API_KEY=..., or point "
                "--base-url / OPENAI_BASE_URL at a local server (vLLM, Ollama, LM Studio, "
                "llama.cpp) that needs none")
        return "not-needed"  # the openai package insists on a value; local servers ignore it


def user_config_dir() -> Path:
    """Where brainnav looks for its config file by default."""
    if sys.platform == "win32":
        return Path(os.environ.get("APPDATA", Path.home() / "AppData" / "Roaming")) / "brainnav"
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Application Support" / "brainnav"
    return Path(os.environ.get("XDG_CONFIG_HOME", Path.home() / ".config")) / "brainnav"


def config_path(explicit: str | Path | None = None) -> Path | None:
    """The config file in use, or None when there is none."""
    if explicit:
        path = Path(explicit).expanduser()
        if not path.is_file():
            raise ModelConfigError(f"model config file {path} does not exist")
        return path
    if os.environ.get("BRAINNAV_CONFIG"):
        return config_path(os.environ["BRAINNAV_CONFIG"])
    for name in ("config.toml", "config.yaml", "config.yml"):
        candidate = user_config_dir() / name
        if candidate.is_file():
            return candidate
    return None


def read_config(path: Path | None) -> dict[str, Any]:
    """The ``model`` table of a config file ({} when there is no file)."""
    if path is None:
        return {}
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text) if path.suffix == ".toml" else yaml.safe_load(text)
    except (OSError, tomllib.TOMLDecodeError, yaml.YAMLError) as error:
        raise ModelConfigError(f"cannot read model config {path}: {error}") from error
    table = (data or {}).get("model", {})
    if not isinstance(table, dict):
        raise ModelConfigError(f"{path}: [model] must be a table")
    return table


def _environment() -> dict[str, Any]:
    env: dict[str, Any] = {}
    if os.environ.get("OPENAI_API_KEY"):
        env["api_key"] = os.environ["OPENAI_API_KEY"]
    if os.environ.get("OPENAI_BASE_URL"):
        env["base_url"] = os.environ["OPENAI_BASE_URL"]
    if os.environ.get("BRAINNAV_MODEL"):
        env["model"] = os.environ["BRAINNAV_MODEL"]
    return env


def load_settings(role: str | None = None, overrides: dict[str, Any] | None = None,
                  config: str | Path | None = None) -> ModelSettings:
    """Settings for one role (``perception``, ``decision`` or None), all sources merged."""
    table = read_config(config_path(config))
    merged: dict[str, Any] = {k: v for k, v in table.items() if k not in ROLES}
    if role is not None and isinstance(table.get(role), dict):
        merged.update(table[role])
    prices = {**DEFAULT_PRICES, **merged.pop("prices", {})}
    merged.update(_environment())
    merged.update({k: v for k, v in (overrides or {}).items() if v is not None})
    merged["prices"] = {**prices, **merged.get("prices", {})}
    try:
        return ModelSettings.model_validate(merged)
    except ValidationError as error:
        raise ModelConfigError(f"invalid model settings: {redact(str(error), merged)}") from None


def redact(text: str, settings: ModelSettings | dict[str, Any] | None = None) -> str:
    """``text`` with the API key (from the settings or the environment) replaced by ***."""
    secrets = [os.environ.get("OPENAI_API_KEY", "")]
    if isinstance(settings, ModelSettings) and settings.api_key is not None:
        secrets.append(settings.api_key.get_secret_value())
    elif isinstance(settings, dict):
        value = settings.get("api_key")
        secrets.append(value.get_secret_value() if isinstance(value, SecretStr)
                       else str(value or ""))
    for secret in secrets:
        if len(secret) >= 4:  # a one-letter dummy would blank every such letter
            text = text.replace(secret, "***")
    return text
