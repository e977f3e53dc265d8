"""Experience reuse: successful trajectories kept in SQLite, replayed on an exact match.

The key is (instruction, environment signature, start pose). The instruction is compared after
normalising case, spaces and end punctuation; the start pose is rounded to 5 cm and 5 degrees.
"""

from __future__ import annotations

import json
import os
import re
import sqlite3
import sys
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from brainnav.errors import ConfigError
from brainnav.types import Pose

_SCHEMA = """
CREATE TABLE IF NOT EXISTS experiences (
    id INTEGER PRIMARY KEY,
    instruction TEXT NOT NULL,
    instruction_key TEXT NOT NULL,
    environment TEXT NOT NULL,
    start_key TEXT NOT NULL,
    step_length REAL NOT NULL,
    cells TEXT NOT NULL,
    final_heading REAL NOT NULL,
    created_at TEXT NOT NULL,
    uses INTEGER NOT NULL DEFAULT 0,
    UNIQUE (instruction_key, environment, start_key)
)
"""


def default_memory_path() -> Path:
    """The experience database under the user's data directory."""
    if sys.platform == "darwin":
        base = Path.home() / "Library" / "Application Support"
    elif sys.platform == "win32":
        base = Path(os.environ.get("APPDATA", Path.home() / "AppData" / "Roaming"))
    else:
        base = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share")
    return base / "brainnav" / "memory.sqlite"


def instruction_key(instruction: str) -> str:
    return re.sub(r"\s+", " ", instruction.strip().lower()).strip(" .!?;,")


def start_key(start: Pose | None) -> str:
    if start is None:
        return "-"
    return f"{round(start.x / 0.05) * 0.05:.2f},{round(start.y / 0.05) * 0.05:.2f}," \
           f"{round(start.heading / 5) * 5 % 360:.0f}"


@dataclass(frozen=True, slots=True)
class Experience:
    id: int
    instruction: str
    environment: str
    start: str
    step_length: float
    cells: tuple[tuple[int, int], ...]  # coordinate-map cells from the start, in order
    final_heading: float
    created_at: str
    uses: int


class ExperienceStore:
    def __init__(self, path: str | Path | None = None) -> None:
        self.path = Path(path) if path is not None else default_memory_path()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path)
            self._db.execute(_SCHEMA)
            self._db.commit()
        except (OSError, sqlite3.Error) as error:
            raise ConfigError(f"{self.path}: cannot open the experience memory: {error}") from None

    def lookup(self, instruction: str, environment: str, start: Pose | None,
               step_length: float) -> Experience | None:
        row = self._db.execute(
            "SELECT * FROM experiences WHERE instruction_key = ? AND environment = ? "
            "AND start_key = ? AND abs(step_length - ?) < 1e-6",
            (instruction_key(instruction), environment, start_key(start), step_length),
        ).fetchone()
        return self._experience(row) if row else None

    def store(self, instruction: str, environment: str, start: Pose | None, step_length: float,
              cells: list[tuple[int, int]], final_heading: float) -> None:
        self._db.execute(
            "INSERT INTO experiences (instruction, instruction_key, environment, start_key, "
            "step_length, cells, final_heading, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?) "
            "ON CONFLICT (instruction_key, environment, start_key) DO UPDATE SET "
            "cells = excluded.cells, final_heading = excluded.final_heading, "
            "step_length = excluded.step_length, created_at = excluded.created_at",
            (instruction, instruction_key(instruction), environment, start_key(start),
             step_length, json.dumps(cells), final_heading,
             datetime.now(UTC).isoformat(timespec="seconds")),
        )
        self._db.commit()

    def mark_used(self, experience: Experience) -> None:
        self._db.execute("UPDATE experiences SET uses = uses + 1 WHERE id = ?", (experience.id,))
        self._db.commit()

    def all(self) -> list[Experience]:
        rows = self._db.execute("SELECT * FROM experiences ORDER BY id").fetchall()
        return [self._experience(row) for row in rows]

    def clear(self) -> int:
        count = self._db.execute("DELETE FROM experiences").rowcount
        self._db.commit()
        return count

    def close(self) -> None:
        self._db.close()

    @staticmethod
    def _experience(row: tuple[Any, ...]) -> Experience:
        (id_, instruction, _key, environment, start, step_length, cells, heading, created,
         uses) = row
        return Experience(id_, instruction, environment, start, step_length,
                          tuple(tuple(c) for c in json.loads(cells)), heading, created, uses)
