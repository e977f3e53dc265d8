"""SIGTERM and SIGHUP do what Ctrl-C does: zero velocity, the summary, exit 128 + signal."""

from __future__ import annotations

import gc
import json
import os
import random
import select
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from brainnav.robots.limo_protocol import FakeChassis
from brainnav.robots.safety import MotorGuard, SpeedLimits
from brainnav.signals import (
    SignalInterrupt,
    deferred,
    exit_code_of,
    reason_of,
    stop_on_signals,
    wait,
)

from .conftest import (
    BRAINNAV,
    LIMO_QUICK,
    assert_stopped_at_once,
    limo_run,
    records,
    settled_commands,
    spawn,
    summary_of,
    wait_until_moving,
)

#: Within this many seconds of the signal the fake chassis must receive zero velocity (it is
#: a few milliseconds on an idle machine; the slack is for a loaded one).
ZERO_WITHIN = 0.5


# ------------------------------------------------------------------ the module in-process
def test_a_signal_raises_once_and_the_handlers_come_back() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with stop_on_signals():
        with pytest.raises(SignalInterrupt) as caught:
            os.kill(os.getpid(), signal.SIGTERM)
            wait(2.0)  # the handler only records: the wait sees it and raises
        assert caught.value.signum == signal.SIGTERM
        assert (reason_of(caught.value), exit_code_of(caught.value)) == ("terminated", 143)
        assert isinstance(caught.value, KeyboardInterrupt)  # Ctrl-C's path handles it
        os.kill(os.getpid(), signal.SIGTERM)  # again while stopping: ignored
        time.sleep(0.05)
    assert signal.getsignal(signal.SIGTERM) is before
    assert exit_code_of(KeyboardInterrupt()) == 130


def test_a_signal_inside_deferred_waits_for_the_end_of_the_block() -> None:
    finished = False
    with stop_on_signals(), pytest.raises(SignalInterrupt, match="SIGHUP"):
        with deferred():
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(0.05)
            finished = True
        pytest.fail("the signal was lost")
    assert finished


def test_a_signal_the_parent_ignores_stays_ignored() -> None:
    previous = signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as nohup does
    try:
        with stop_on_signals():
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(0.05)
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, previous)


def test_a_signal_during_a_motor_frame_lets_the_frame_finish() -> None:
    written: list[tuple[float, float]] = []

    def send(linear: float, angular: float) -> None:
        if linear:  # the signal lands half way through writing the frame
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.02)
        written.append((linear, angular))

    guard = MotorGuard(send, SpeedLimits())
    try:
        with stop_on_signals(), pytest.raises(SignalInterrupt):
            guard.command(0.2, 0.0)
        assert written == [(0.2, 0.0)] and guard.last_command == (0.2, 0.0)
    finally:
        guard.close()
    assert written[-1] == (0.0, 0.0)


# ----------------------------------------------------------- brainnav run, on the Limo
@pytest.mark.parametrize(("signum", "code", "reason"),
                         [(signal.SIGTERM, 143, "terminated"), (signal.SIGHUP, 129, "hung up"),
                          (signal.SIGINT, 130, "interrupted")],
                         ids=["SIGTERM", "SIGHUP", "SIGINT"])
def test_run_on_the_limo_stops_on_a_signal_mid_motion(chassis: FakeChassis, tmp_path: Path,
                                                      signum: int, code: int,
                                                      reason: str) -> None:
    out = tmp_path / "run"
    process = spawn(limo_run(chassis.port, out))
    wait_until_moving(chassis, process)
    time.sleep(random.uniform(0.05, 0.4))  # somewhere in the turn
    sent = time.monotonic()
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    first_zero = assert_stopped_at_once(settled_commands(chassis, sent), ZERO_WITHIN)
    print(f"{signal.Signals(signum).name}: zero velocity {first_zero * 1000:.1f} ms after it")
    assert summary_of(out)["reason"] == reason
    events = [r for r in records(out) if r["type"] == "event" and r["kind"] == "interrupted"]
    assert events and events[0]["reason"] == reason
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1].startswith(f"brainnav: {reason}")


LAUNCH_ON_A_TERMINAL = (
    "import fcntl, os, sys, termios; os.setsid(); fcntl.ioctl(0, termios.TIOCSCTTY, 0); "
    "os.execv(sys.executable, [sys.executable, '-m', 'brainnav', *sys.argv[1:]])")


def test_a_dropped_terminal_hangs_up_the_run(chassis: FakeChassis, tmp_path: Path) -> None:
    """The SSH session drops: the kernel hangs the terminal up, sends SIGHUP, and every later
    write to it fails. The run still stops the robot, writes its summary and exits 129."""
    out = tmp_path / "run"
    master, terminal = os.openpty()
    command = limo_run(chassis.port, out)
    process = subprocess.Popen([sys.executable, "-c", LAUNCH_ON_A_TERMINAL,
                                *command[len(BRAINNAV):]],
                               stdin=terminal, stdout=terminal, stderr=terminal)
    os.close(terminal)
    shown: list[bytes] = []
    hang_up = threading.Event()

    def terminal_side() -> None:
        """Reads what the run shows (a terminal nobody reads would block it), then closes
        the terminal's master end when told: the kernel hangs the terminal up."""
        try:
            while not hang_up.is_set():
                if select.select([master], [], [], 0.02)[0]:
                    try:
                        shown.append(os.read(master, 4096))
                    except OSError:
                        return
        finally:
            os.close(master)

    reader = threading.Thread(target=terminal_side, daemon=True)
    reader.start()
    try:
        wait_until_moving(chassis, process)  # type: ignore[arg-type]
        time.sleep(0.2)
    finally:
        hung_up = time.monotonic()
        hang_up.set()
        reader.join(timeout=5)
    assert process.wait(timeout=60) == 129, b"".join(shown).decode(errors="replace")
    assert_stopped_at_once(settled_commands(chassis, hung_up), ZERO_WITHIN)
    assert summary_of(out)["reason"] == "hung up"


# --------------------------------------------------------- brainnav run, in the simulator
@pytest.mark.slow  # a subprocess
def test_run_in_the_simulator_writes_its_summary_on_sigterm(tmp_path: Path) -> None:
    out = tmp_path / "run"
    process = spawn([*BRAINNAV, "run", "--task", "paper-5", "--out", str(out),
                     "--no-experience", "--width", "64", "--height", "48"],
                    stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    log = out / "episode.jsonl"
    while not (log.exists() and log.read_text(encoding="utf-8").count('"type":"step"') >= 1):
        assert process.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143, stderr
    summary = summary_of(out)
    assert summary["reason"] == "terminated" and summary["steps"] >= 1
    assert (out / "report.html").exists()  # the reports are written as after Ctrl-C


# ----------------------------------------------- a signal at any point of an episode
def _sigterm_on_call(monkeypatch: pytest.MonkeyPatch, owner: object, name: str,
                     nth: int = 1, inside: Callable[[], None] | None = None) -> list[int]:
    """Patch ``owner.name`` so that its ``nth`` call sends this process SIGTERM (after
    ``inside``, when given, or itself) and then does its work; returns the call counter."""
    original = getattr(owner, name)
    calls = [0]

    def patched(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        if calls[0] == nth:
            (inside or _sigterm)()
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, patched)
    return calls


def _sigterm() -> None:
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(0.01)  # the handler has run by the next bytecode of the main thread


class _SignalsInItsFinalizer:
    """Garbage whose finalizer gets the signal, as rerun's RecordingStream.__del__ did: an
    exception raised there is printed as "Exception ignored" and dropped."""

    def __init__(self) -> None:
        self.cycle = self  # only the collector frees it: its __del__ runs inside gc.collect

    def __del__(self) -> None:
        _sigterm()


def _finalizer_signals() -> None:
    _SignalsInItsFinalizer()
    gc.collect()


def _in_a_render(monkeypatch: pytest.MonkeyPatch) -> None:
    from brainnav.sim.render import OffscreenRenderer

    _sigterm_on_call(monkeypatch, OffscreenRenderer, "rgb", nth=6)  # the second step's views


def _in_a_finalizer(monkeypatch: pytest.MonkeyPatch) -> None:
    from brainnav.sim.render import OffscreenRenderer

    _sigterm_on_call(monkeypatch, OffscreenRenderer, "rgb", nth=6, inside=_finalizer_signals)


def _in_a_step_write(monkeypatch: pytest.MonkeyPatch) -> None:
    from brainnav.episode.writer import EpisodeWriter

    _sigterm_on_call(monkeypatch, EpisodeWriter, "write_step", nth=2)


def _in_the_summary_write(monkeypatch: pytest.MonkeyPatch) -> None:
    from brainnav.episode.writer import EpisodeWriter

    _sigterm_on_call(monkeypatch, EpisodeWriter, "write_summary")


def _in_a_report_write(monkeypatch: pytest.MonkeyPatch) -> None:
    import brainnav.report.html

    _sigterm_on_call(monkeypatch, brainnav.report.html, "write_report")


#: (where the signal lands, whether the episode was still running then)
POINTS = [(_in_a_render, True), (_in_a_finalizer, True), (_in_a_step_write, True),
          (_in_the_summary_write, False), (_in_a_report_write, False)]


@pytest.mark.slow  # episodes in the simulator
@pytest.mark.parametrize(("arrange", "mid_episode"), POINTS,
                         ids=["render", "finalizer", "step-write", "summary-write",
                              "report-write"])
def test_sigterm_at_any_point_of_an_episode_exits_143(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        arrange: Callable[[pytest.MonkeyPatch], None], mid_episode: bool) -> None:
    from brainnav.cli.main import main

    arrange(monkeypatch)
    out = tmp_path / "run"
    code = main(["run", "--task", "paper-5", "--out", str(out), "--no-experience",
                 "--width", "64", "--height", "48"])
    err = capsys.readouterr().err
    assert code == 143, err
    assert err.strip().splitlines()[-1] == "brainnav: terminated (SIGTERM)", err
    assert "Exception ignored" not in err and "Traceback" not in err
    summary = summary_of(out)
    if mid_episode:  # the loop stopped for it at its next check point
        assert summary["reason"] == "terminated", summary
        events = [r for r in records(out) if r["type"] == "event"]
        assert any(e["kind"] == "interrupted" for e in events), events
    else:  # the episode had ended on its own: its summary stands, the exit code says it
        assert summary["reason"] != "terminated", summary
    assert (out / "report.html").exists()  # the reports are written as after Ctrl-C


@pytest.mark.slow  # an episode in the simulator against the scripted model server
def test_sigterm_during_a_model_call_wakes_it_and_exits_143(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    from brainnav.cli.main import main
    from brainnav.models.demo import brainnav_script, move
    from brainnav.models.scripted import ScriptedServer

    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-episode-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")
    hang = 60.0  # the second decision hangs: only the signal ends the wait for it
    script = brainnav_script([move("front"), {**move("front"), "delay": hang}])
    out = tmp_path / "run"
    with ScriptedServer(script) as server:

        def signal_once_the_call_hangs() -> None:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                decisions = [r for r in list(server.requests)
                             if "decision" in json.dumps(r["body"]).lower()]
                if len(decisions) >= 2:
                    time.sleep(0.3)  # well inside the HTTP read
                    _sigterm()
                    return
                time.sleep(0.02)

        threading.Thread(target=signal_once_the_call_hangs, daemon=True).start()
        begin = time.monotonic()
        code = main(["run", "--task", "paper-1", "--brain", "llm", "--width", "64",
                     "--height", "48", "--no-experience", "--out", str(out), "--base-url",
                     server.base_url, "--model-backoff", "0.01"])
        took = time.monotonic() - begin
    err = capsys.readouterr().err
    assert code == 143, err
    assert took < hang, "the signal waited for the model's answer"
    assert summary_of(out)["reason"] == "terminated"


# ------------------------------------------------------------------ brainnav robot check
def test_robot_check_stops_on_sigterm_mid_turn(chassis: FakeChassis) -> None:
    process = spawn([*BRAINNAV, "robot", "check", "--robot", "limo", "--port", chassis.port,
                     *LIMO_QUICK, "--move", "--angle", "300"])
    wait_until_moving(chassis, process)
    time.sleep(0.2)
    sent = time.monotonic()
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143, stderr
    assert_stopped_at_once(settled_commands(chassis, sent), ZERO_WITHIN)
    assert "Traceback" not in stderr


# -------------------------------------------------------------------- brainnav sim serve
@pytest.mark.slow  # a subprocess
@pytest.mark.parametrize(("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129)],
                         ids=["SIGTERM", "SIGHUP"])
def test_sim_serve_stops_on_a_signal(monkeypatch: pytest.MonkeyPatch, signum: int,
                                     code: int) -> None:
    pytest.importorskip("rclpy")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    from ros2_fakes import free_domain

    monkeypatch.setenv("ROS_DOMAIN_ID", str(free_domain(100, 160)))
    process = spawn([*BRAINNAV, "sim", "serve", "--ros2", "--width", "64", "--height", "48"],
                    stderr=subprocess.STDOUT)
    assert process.stdout is not None
    line = process.stdout.readline()
    assert "serving scene" in line, line
    time.sleep(0.3)
    process.send_signal(signum)
    output, _ = process.communicate(timeout=30)
    assert process.returncode == code, output
    assert "served" in output and "Traceback" not in output
