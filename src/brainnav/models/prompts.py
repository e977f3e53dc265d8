"""Prompt templates shipped as package data (``brainnav/models/prompts/*.txt``).

Templates use ``$name`` placeholders (``$$`` is a dollar sign), so the JSON examples inside
them need no escaping. Rendering is strict both ways: a placeholder with no value and a value
with no placeholder are errors, so a renamed variable cannot silently leave a blank.
"""

from __future__ import annotations

from importlib import resources
from string import Template

from brainnav.errors import UsageError

_PACKAGE = "brainnav.models"
_FOLDER = "prompts"


class PromptError(UsageError):
    """A prompt template that does not exist or does not fit the variables given."""


def prompt_names() -> list[str]:
    folder = resources.files(_PACKAGE).joinpath(_FOLDER)
    return sorted(p.name.removesuffix(".txt") for p in folder.iterdir()
                  if p.name.endswith(".txt"))


def template_text(name: str) -> str:
    path = resources.files(_PACKAGE).joinpath(_FOLDER, f"{name}.txt")
    if not path.is_file():
        raise PromptError(f"no prompt template {name!r}; one of {', '.join(prompt_names())}")
    return path.read_text(encoding="utf-8")


def placeholders(name: str) -> set[str]:
    template = Template(template_text(name))
    return set(template.get_identifiers())


def render(name: str, **values: object) -> str:
    """The template filled in; PromptError on a missing or an unexpected variable."""
    template = Template(template_text(name))
    if not template.is_valid():
        raise PromptError(f"prompt template {name!r} has a malformed placeholder")
    wanted = set(template.get_identifiers())
    missing, extra = wanted - set(values), set(values) - wanted
    if missing:
        raise PromptError(f"prompt {name!r} needs {', '.join(sorted(missing))}")
    if extra:
        raise PromptError(f"prompt {name!r} has no placeholder for {', '.join(sorted(extra))}")
    return template.substitute({k: str(v) for k, v in values.items()}).strip()
