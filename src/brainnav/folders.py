"""Output folders given on the command line (``--out``): made, or one UsageError saying why
not (a file is in the way, a read-only or full disk, no permission)."""

from __future__ import annotations

from pathlib import Path

from brainnav.errors import UsageError

_PROBE = ".brainnav-write-check"


def make_folder(folder: Path, flag: str = "--out") -> Path | None:
    """Create ``folder`` (and its parents) and check a file can be written in it; the
    outermost folder this created (None when it existed), so a refused run can remove it."""
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{flag} {folder} is a file, not a folder; choose another {flag}")
    missing = [p for p in (folder, *folder.parents) if not p.exists()]
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / _PROBE
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        raise UsageError(f"cannot write to {folder} ({flag}): "
                         f"{error.strerror or error}") from None
    return missing[-1] if missing else None


__all__ = ["make_folder"]
