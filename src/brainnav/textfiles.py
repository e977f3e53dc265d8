"""Text files a user hands in (scenes, task files, run configs): read as UTF-8, or one line
that names the file and says what is wrong with it."""

from __future__ import annotations

from pathlib import Path

from brainnav.errors import ConfigError


def read_text_file(path: Path, what: str, kinds: str,
                   error: type[ConfigError] = ConfigError) -> str:
    """The text of ``path``; ``what`` names the file ("scene file"), ``kinds`` the formats it
    should be in ("a .yaml file"), for the message when its bytes are not UTF-8."""
    try:
        return path.read_text(encoding="utf-8")
    except OSError as problem:
        raise error(f"{path}: cannot read {what}: {problem.strerror or problem}") from None
    except UnicodeDecodeError as problem:
        raise error(f"{path}: a {what} is UTF-8 text; byte {problem.start} is not "
                    f"(is it {kinds}?)") from None


__all__ = ["read_text_file"]
