"""What an ``.rrd`` file holds, read back with Rerun's own loader (for tests and for
``brainnav view --save``'s closing line)."""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

from brainnav.viewer import quiet_rerun
from brainnav.viewer.live import rerun_executable


@dataclass(frozen=True)
class RecordingContents:
    entities: frozenset[str]  # entity paths, without the leading "/"
    steps: tuple[int, ...]  # the step timeline's values, sorted


def read_contents(path: str | Path) -> RecordingContents:
    """Entity paths and step indices of the first recording in ``path`` (rerun.chunk)."""
    quiet_rerun()
    from rerun.chunk import RrdReader

    entities: set[str] = set()
    steps: set[int] = set()
    # stream(), not store(): it also reads a file without its footer (a killed run's)
    for chunk in RrdReader(str(path)).stream():
        entity = chunk.entity_path.lstrip("/")
        if not entity.startswith("__"):  # the recording's own properties
            entities.add(entity)
        if not chunk.is_static and "step" in chunk.timeline_names:
            steps.update(chunk.to_record_batch().column("step").to_pylist())
    return RecordingContents(frozenset(entities), tuple(sorted(steps)))


def verify(path: str | Path, timeout: float = 120.0) -> str:
    """Run ``rerun rrd verify`` on ``path``; its output, or RuntimeError when it fails."""
    executable = rerun_executable()
    if executable is None:
        raise RuntimeError("no `rerun` executable to verify with")
    env = {**os.environ, "RERUN_ANALYTICS": "off"}
    done = subprocess.run([executable, "rrd", "verify", str(path)], capture_output=True,
                          text=True, timeout=timeout, env=env, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"rerun rrd verify {path} failed: {done.stderr or done.stdout}")
    return done.stdout + done.stderr
