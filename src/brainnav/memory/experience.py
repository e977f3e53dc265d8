"""Experience reuse: successful trajectories kept in SQLite, replayed on an exact match.

The key is (instruction, environment signature, start pose). The instruction is compared after
normalising case, spaces and end punctuation; the start pose is rounded to 5 cm and 5 degrees.

A trajectory is kept as legs, one per subgoal, each ending where its subgoal was reached: the
replay passes every place a subgoal needed, and loops are removed only inside a leg. A leg
whose subgoal was literal motions keeps those commands, to be carried out as they were.
Experiences stored before legs were kept (their ``legs`` column is empty) may skip a subgoal;
:meth:`ExperienceStore.lookup` does not offer them, and the next success replaces them.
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
from brainnav.types import MacroAction, Pose

Cell = tuple[int, int]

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
    legs TEXT,
    UNIQUE (instruction_key, environment, start_key)
)
"""
_COLUMNS = ("id, instruction, environment, start_key, step_length, cells, final_heading, "
            "created_at, uses, legs")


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
class Leg:
    """One subgoal's stretch of a stored trajectory, from where the previous subgoal was
    reached (or the start) to where this one was.

    Without ``commands``: ``cells`` is the loop-free path of coordinate-map cells to walk with
    absolute orientation. With ``commands``: the subgoal was literal motions; they are carried
    out in order, and ``cells`` holds only the cells the leg begins and ends at."""

    cells: tuple[Cell, ...]
    commands: tuple[MacroAction, ...] = ()

    def __post_init__(self) -> None:
        if not self.cells:
            raise ValueError("a leg begins somewhere: it needs at least one cell")

    @property
    def moves(self) -> int:
        return len(self.commands) if self.commands else len(self.cells) - 1

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"cells": [list(c) for c in self.cells]}
        if self.commands:
            data["commands"] = [c.value for c in self.commands]
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Leg:
        return cls(tuple((int(c[0]), int(c[1])) for c in data["cells"]),
                   tuple(MacroAction(c) for c in data.get("commands", ())))


def path_of(legs: tuple[Leg, ...] | list[Leg]) -> list[Cell]:
    """The cells the legs go through, each waypoint once."""
    cells: list[Cell] = []
    for leg in legs:
        for cell in leg.cells:
            if not cells or cells[-1] != cell:
                cells.append(cell)
    return cells


@dataclass(frozen=True, slots=True)
class Experience:
    id: int
    instruction: str
    environment: str
    start: str
    step_length: float
    cells: tuple[Cell, ...]  # coordinate-map cells from the start, in order (waypoints kept)
    final_heading: float
    created_at: str
    uses: int
    legs: tuple[Leg, ...] = ()  # empty: stored before legs were kept (not replayed)

    @property
    def moves(self) -> int:
        return sum(leg.moves for leg in self.legs) if self.legs else len(self.cells) - 1


class ExperienceStore:
    def __init__(self, path: str | Path | None = None) -> None:
        self.path = Path(path) if path is not None else default_memory_path()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path)
            self._db.execute(_SCHEMA)
            columns = {row[1] for row in self._db.execute("PRAGMA table_info(experiences)")}
            if "legs" not in columns:  # a store written before legs were kept
                self._db.execute("ALTER TABLE experiences ADD COLUMN legs TEXT")
            self._db.commit()
        except (OSError, sqlite3.Error) as error:
            raise ConfigError(f"{self.path}: cannot open the experience memory: {error}") from None

    def lookup(self, instruction: str, environment: str, start: Pose | None,
               step_length: float) -> Experience | None:
        """The experience stored for this key, if one with legs is (an older one is not
        offered: it may skip a place a subgoal needed)."""
        row = self._db.execute(
            f"SELECT {_COLUMNS} FROM experiences WHERE instruction_key = ? AND environment = ? "
            "AND start_key = ? AND abs(step_length - ?) < 1e-6 AND legs IS NOT NULL",
            (instruction_key(instruction), environment, start_key(start), step_length),
        ).fetchone()
        return self._experience(row) if row else None

    def store(self, instruction: str, environment: str, start: Pose | None, step_length: float,
              cells: list[Cell] | None, final_heading: float,
              legs: list[Leg] | tuple[Leg, ...] | None = None) -> None:
        """Keep a trajectory: its ``legs``, or one leg walking ``cells``."""
        if legs is None:
            if not cells:
                raise ValueError("store() needs cells or legs")
            legs = (Leg(tuple(cells)),)
        cells = path_of(legs)
        self._db.execute(
            "INSERT INTO experiences (instruction, instruction_key, environment, start_key, "
            "step_length, cells, final_heading, created_at, legs) "
            "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) "
            "ON CONFLICT (instruction_key, environment, start_key) DO UPDATE SET "
            "cells = excluded.cells, final_heading = excluded.final_heading, "
            "step_length = excluded.step_length, created_at = excluded.created_at, "
            "legs = excluded.legs",
            (instruction, instruction_key(instruction), environment, start_key(start),
             step_length, json.dumps(cells), final_heading,
             datetime.now(UTC).isoformat(timespec="seconds"),
             json.dumps([leg.to_json() for leg in legs])),
        )
        self._db.commit()

    def mark_used(self, experience: Experience) -> None:
        self._db.execute("UPDATE experiences SET uses = uses + 1 WHERE id = ?", (experience.id,))
        self._db.commit()

    def all(self) -> list[Experience]:
        rows = self._db.execute(f"SELECT {_COLUMNS} FROM experiences ORDER BY id").fetchall()
        return [self._experience(row) for row in rows]

    def clear(self) -> int:
        count = self._db.execute("DELETE FROM experiences").rowcount
        self._db.commit()
        return count

    def close(self) -> None:
        self._db.close()

    @staticmethod
    def _experience(row: tuple[Any, ...]) -> Experience:
        (id_, instruction, environment, start, step_length, cells, heading, created, uses,
         legs) = row
        return Experience(id_, instruction, environment, start, step_length,
                          tuple((int(c[0]), int(c[1])) for c in json.loads(cells)), heading,
                          created, uses,
                          tuple(Leg.from_json(leg) for leg in json.loads(legs)) if legs else ())
