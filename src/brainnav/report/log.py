"""The episode log: ``episode.jsonl`` with one JSON object per line, flushed as written.

Line types, in order: one ``episode`` header, one ``step`` per loop iteration, zero or more
``event`` lines (errors, interruptions, experience replay), and one ``summary`` when the episode
ends (missing if the process was killed: everything before it is still there). Images go to
``images/step{NNN}_{view}.jpg`` beside the log. Every report and metric is computed from this
file, never from hidden state.

Record fields (all positions in metres, headings in degrees, 0 = the robot's initial facing,
clockwise positive):

- episode: id, instruction, scene (or null), robot, brain, task (or null), goals (list of goal
  dicts as in brainnav.tasks), subgoals (list of text), start_true_pose (or null), config,
  started_at (ISO time)
- step: step, time (robot seconds), place (id), pose (odometry), true_pose (or null), images
  {view: relative path}, perception [view dicts: direction, heading, walkable, free_distance,
  description, objects [category, colour, name, distance, bearing, label]], map {current,
  heading, pose, candidates [direction (0-3 = front, right, back, left), place, heading,
  walkable, free_distance, visited, position], places [id, position [x, y] or null, visited],
  edges [[a, b, kind]], has_coordinates, has_topology}, recall (text), decision
  {thought, plan, action {kind, place, path}, commands, subgoal_index} or null, motion [{action,
  collided, obstacle, distance_moved, angle_turned, pose, true_pose}], reused_experience (bool),
  model_calls (list of call records, empty offline)
- event: step, kind, message
- summary: see brainnav.agent.EpisodeSummary
"""

from __future__ import annotations

import dataclasses
import enum
import io
import json
import math
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, Any

import numpy as np
from PIL import Image

LOG_NAME = "episode.jsonl"
IMAGE_DIR = "images"


_PLAIN = (str, int, bool, type(None))


def to_jsonable(value: Any) -> Any:
    """Dataclasses, enums, tuples, numpy scalars and non-finite floats as plain JSON values."""
    kind = type(value)
    if kind in _PLAIN:  # the common case first: logs are mostly numbers and words
        return value
    if kind is float:
        return value if math.isfinite(value) else to_jsonable_float(value)
    if kind is dict:
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if kind is list or kind is tuple:
        return [to_jsonable(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not isinstance(getattr(value, f.name), np.ndarray)}
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float):
        return to_jsonable_float(float(value))
    if isinstance(value, Path):
        return str(value)
    return value


def to_jsonable_float(value: float) -> float | str | None:
    """JSON has no infinities: they are written as strings, NaN as null."""
    if math.isfinite(value):
        return value
    return None if math.isnan(value) else ("inf" if value > 0 else "-inf")


class EpisodeLog:
    """Appends records to ``run_dir/episode.jsonl``; each line is flushed to disk at once."""

    def __init__(self, run_dir: str | Path, image_quality: int = 85) -> None:
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        (self.run_dir / IMAGE_DIR).mkdir(exist_ok=True)
        self.path = self.run_dir / LOG_NAME
        self._file: IO[str] | None = self.path.open("a", encoding="utf-8")
        self._quality = image_quality

    def write(self, record_type: str, **fields: Any) -> None:
        if self._file is None:
            raise ValueError("the episode log is closed")
        record = {"type": record_type, **to_jsonable(fields)}
        self._file.write(json.dumps(record, ensure_ascii=False) + "\n")
        self._file.flush()

    def header(self, **fields: Any) -> None:
        self.write("episode", started_at=datetime.now(UTC).isoformat(timespec="seconds"),
                   **fields)

    def event(self, step: int, kind: str, message: str) -> None:
        self.write("event", step=step, kind=kind, message=message)

    def save_image(self, step: int, view: str, rgb: np.ndarray) -> str:
        """Write one view as JPEG; returns its path relative to the run folder."""
        relative = f"{IMAGE_DIR}/step{step:03d}_{view}.jpg"
        buffer = io.BytesIO()
        Image.fromarray(rgb).save(buffer, format="JPEG", quality=self._quality)
        (self.run_dir / relative).write_bytes(buffer.getvalue())
        return relative

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> EpisodeLog:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def read_log(run_dir: str | Path) -> list[dict[str, Any]]:
    """Every complete record of a run's log (a torn last line from a crash is skipped)."""
    path = Path(run_dir) / LOG_NAME
    records = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return records
