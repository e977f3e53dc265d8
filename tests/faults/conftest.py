"""Helpers of the fault-injection tests: the fake chassis, ``brainnav`` in a subprocess or in
this process, and what the chassis received."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("serial")

from brainnav.robots.limo_protocol import FakeChassis
from quick_runs import in_process

BRAINNAV = [sys.executable, "-m", "brainnav"]
#: A Limo that turns quickly, with a synthetic camera (the options of `robot check` too).
LIMO_QUICK = ["--camera", "synthetic", "--angular-speed", "2", "--max-angular", "2.5",
              "--linear-speed", "0.5"]
#: ... and small images (options of `brainnav run`).
LIMO_FAST = [*LIMO_QUICK, "--width", "64", "--height", "48"]


@pytest.fixture
def chassis() -> Iterator[FakeChassis]:
    with FakeChassis() as fake:
        yield fake


def limo_run(port: str, out: Path, *extra: str) -> list[str]:
    """`brainnav run` on the Limo at ``port``: blind perception (a real robot's images carry
    no simulator truth), no experience store."""
    return [*BRAINNAV, "run", "--robot", "limo", "--port", port, *LIMO_FAST, "--perception",
            "blind", "--no-experience", "--out", str(out), *extra, "Find a blue trash can"]


def spawn(command: list[str], **kwargs: Any) -> subprocess.Popen[str]:
    kwargs.setdefault("stdout", subprocess.PIPE)
    kwargs.setdefault("stderr", subprocess.PIPE)
    env = dict(kwargs.pop("env", os.environ))
    env.setdefault("MUJOCO_GL", "egl")
    return subprocess.Popen(command, text=True, env=env, **kwargs)


#: ``cli(command, cwd)``: a ``brainnav`` command line run in this process.
Cli = Callable[[list[str], Path], subprocess.CompletedProcess[str]]


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> Cli:
    """Runs ``command`` (``[*BRAINNAV, ...]``) through ``brainnav.cli.main.main`` in ``cwd`` and
    returns what a subprocess would: the exit code, stdout and stderr. Use it wherever the
    process itself (a signal, a closed descriptor, isolation) is not what the test is about:
    it saves the interpreter's start-up, seconds a command (quick_runs.in_process)."""

    def run(command: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
        assert command[:len(BRAINNAV)] == BRAINNAV, command
        monkeypatch.chdir(cwd)
        done = in_process(command[len(BRAINNAV):], capsys)
        return subprocess.CompletedProcess(command, done.returncode, done.stdout, done.stderr)

    return run


def moving(chassis: FakeChassis) -> bool:
    last = chassis.last_command
    return last is not None and (last.linear != 0.0 or last.angular != 0.0)


def wait_until_moving(chassis: FakeChassis, process: subprocess.Popen[str],
                      timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not moving(chassis):
        assert process.poll() is None, f"the command ended first: {process.communicate()}"
        assert time.monotonic() < deadline, "the robot never moved"
        time.sleep(0.005)


def commands_since(chassis: FakeChassis, since: float) -> list[tuple[float, float, float]]:
    """(seconds after ``since``, linear, angular) of every command received after it."""
    return [(t - since, c.linear, c.angular) for t, c in list(chassis.commands) if t >= since]


def settled_commands(chassis: FakeChassis, since: float) -> list[tuple[float, float, float]]:
    """The commands after ``since`` once the chassis' reader has caught up with the pty."""
    time.sleep(0.1)  # the chassis reads its pty every 10 ms
    return commands_since(chassis, since)


def assert_stopped_at_once(commands: list[tuple[float, float, float]], within: float) -> float:
    """Zero velocity came within ``within`` s and nothing but zero after it; returns when."""
    zeros = [t for t, linear, angular in commands if linear == 0.0 and angular == 0.0]
    assert zeros, f"no zero velocity after the fault: {commands[-5:]}"
    first = zeros[0]
    assert first < within, f"zero velocity came {first:.3f} s after the fault"
    after = [(linear, angular) for t, linear, angular in commands if t >= first]
    assert set(after) == {(0.0, 0.0)}, f"the robot was moved again after the stop: {after}"
    return first


def records(out: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in
            (out / "episode.jsonl").read_text(encoding="utf-8").splitlines()]


def summary_of(out: Path) -> dict[str, Any]:
    last = records(out)[-1]
    assert last["type"] == "summary", last
    return last
