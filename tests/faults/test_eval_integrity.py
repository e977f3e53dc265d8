"""Evaluation integrity (issue 12, items 4-6): a resume compares settings, infrastructure
failures are errored rather than the agent's failures, one evaluation per folder, whole
results, and SIGTERM stops the workers too."""

from __future__ import annotations

import errno
import json
import os
import signal
import socket
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from brainnav.cli.main import main
from brainnav.errors import (
    LinkLostError,
    ModelReplyError,
    ModelUnavailableError,
    PerceptionError,
    RobotConnectionError,
)
from brainnav.eval import run as eval_run
from brainnav.eval.integrity import LOCK_FILE, SETTINGS_FILE, infrastructure_error
from brainnav.eval.metrics import aggregate
from brainnav.eval.run import METRICS_FILE, EvalSettings, evaluate, finished, plan_jobs
from brainnav.tasks.suites import paper_suite

from .conftest import BRAINNAV, Cli, spawn

pytestmark = pytest.mark.slow  # evaluations, most in subprocesses

#: Two short paper tasks with the random walk, small images: a few seconds per run.
SMALL = ["--suite", "paper", "--limit", "2", "--agents", "random", "--no-plots",
         "--width", "64", "--height", "48"]


def _eval(out: Path, *extra: str) -> int:
    return main(["eval", *SMALL, "--out", str(out), *extra])


def _metrics_files(out: Path) -> list[Path]:
    return sorted((out / "episodes").glob("*/*/h*/trial*/" + METRICS_FILE))


# ----------------------------------------------------------- 4. resume compares settings
def test_a_resume_with_other_settings_is_refused_naming_each_difference(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "results"
    assert _eval(out) == 0
    recorded = json.loads((out / SETTINGS_FILE).read_text(encoding="utf-8"))
    assert recorded["seed"] == 0 and recorded["agents"] == ["random"]
    before = {p: p.read_text() for p in _metrics_files(out)}
    capsys.readouterr()

    assert _eval(out, "--seed", "3", "--hallucination", "0.2", "--max-steps", "5") == 2
    err = capsys.readouterr().err
    # another level is no other setting: a sweep may grow (tests/test_eval_sweep.py)
    assert "seed 0 (now 3)" in err and "hallucination" not in err
    assert "step budget (--max-steps) none (now 5)" in err
    assert "Traceback" not in err and "--new-out" in err

    assert main(["eval", *SMALL[:4], "--agents", "random,oracle", "--no-plots", "--width",
                 "64", "--height", "48", "--out", str(out)]) == 2
    assert "agents random (now oracle,random)" in capsys.readouterr().err
    assert _eval(out, "--brain", "llm") == 2
    err = capsys.readouterr().err
    assert "brain rule (now llm)" in err and "model none (now " in err
    # nothing was run or relabelled
    assert {p: p.read_text() for p in _metrics_files(out)} == before
    assert _eval(out) == 0  # the same settings resume
    assert "ran 0 episodes (2 already done)" in capsys.readouterr().err


def test_new_out_runs_into_a_fresh_folder_and_resumes_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "results"
    assert _eval(out) == 0
    assert _eval(out, "--seed", "7", "--new-out") == 0
    fresh = tmp_path / "results-2"
    assert f"running into {fresh}" in capsys.readouterr().err
    assert json.loads((fresh / SETTINGS_FILE).read_text())["seed"] == 7
    assert json.loads((out / SETTINGS_FILE).read_text())["seed"] == 0
    assert len(_metrics_files(fresh)) == 2
    assert _eval(out, "--seed", "7", "--new-out") == 0  # finds its own folder again
    assert "ran 0 episodes (2 already done)" in capsys.readouterr().err
    assert not (tmp_path / "results-3").exists()


def test_a_folder_of_results_without_settings_is_not_resumed_blindly(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "results"
    assert _eval(out) == 0
    (out / SETTINGS_FILE).unlink()  # an evaluation from before settings were recorded
    assert _eval(out) == 2
    assert "no settings.json" in capsys.readouterr().err


# ------------------------------------------------------- 5. infrastructure is not the agent
def test_what_counts_as_infrastructure() -> None:
    assert infrastructure_error(ModelUnavailableError("down")).startswith("model server")
    assert infrastructure_error(LinkLostError("serial gone", True, "the cable")
                                ).startswith("robot link")
    assert infrastructure_error(RobotConnectionError("no answer")).startswith("robot link")
    full = OSError(errno.ENOSPC, "No space left on device")
    assert infrastructure_error(full).startswith("disk")
    try:  # wrapped by a part that failed because of it
        try:
            raise ModelUnavailableError("timeout")
        except ModelUnavailableError as cause:
            raise PerceptionError("could not perceive") from cause
    except PerceptionError as wrapped:
        assert infrastructure_error(wrapped).startswith("model server")
    # the agent's own failures stay navigation failures
    assert infrastructure_error(ModelReplyError("invalid JSON every time")) is None
    assert infrastructure_error(RuntimeError("a bug")) is None
    assert infrastructure_error(OSError(errno.ENOENT, "no such file")) is None


def test_an_unreachable_model_server_errors_the_episodes_and_the_exit(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    config = tmp_path / "model.toml"
    config.write_text("[model]\nretries = 0\ntimeout = 2\n", encoding="utf-8")
    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    monkeypatch.setenv("BRAINNAV_CONFIG", str(config))
    monkeypatch.setenv("OPENAI_BASE_URL", f"http://127.0.0.1:{port}/v1")
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    out = tmp_path / "results"
    args = ["--agents", "brainnav", "--brain", "llm"]
    assert _eval(out, *args) == 3  # EXIT_ERRORED
    captured = capsys.readouterr()
    assert "2 of 2 episodes errored" in captured.err and "Traceback" not in captured.err
    for path in _metrics_files(out):
        metrics = json.loads(path.read_text())
        assert metrics["error"].startswith("model server: ModelUnavailableError")
        assert metrics["success"] is False  # recorded, but counted in no metric
    summary = (out / "summary.md").read_text()
    assert "## Errored episodes" in summary and "excluded from every metric" in summary
    csv = (out / "summary.csv").read_text().splitlines()
    assert csv[0].endswith(",errored") and csv[1].endswith(",2")
    assert _eval(out, *args) == 3  # a resume runs the errored episodes again
    assert "ran 2 episodes (0 already done)" in capsys.readouterr().err


def _two_jobs(out: Path) -> list[eval_run.Job]:
    tasks = [t for t in paper_suite() if t.id in ("paper-4-lab", "paper-10-lab")]
    return plan_jobs(tasks, ["random"], 1, out, EvalSettings(width=64, height=48))


def test_a_dropped_robot_link_and_a_full_disk_are_errored_and_rerun(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import brainnav.run.runner

    real = brainnav.run.runner.run_episode
    faults: dict[str, BaseException] = {
        "paper-4-lab": LinkLostError("the serial link dropped", True, "the cable"),
        "paper-10-lab": OSError(errno.ENOSPC, "No space left on device")}

    def flaky(instruction: Any, options: Any, observers: Any = (), task: Any = None,
              **more: Any) -> Any:
        fault = faults.get(task.id)
        if fault is not None:
            raise fault
        return real(instruction, options, observers, task, **more)

    monkeypatch.setattr(brainnav.run.runner, "run_episode", flaky)
    jobs = _two_jobs(tmp_path)
    result = evaluate(jobs)
    assert [r.error.split(":")[0] for r in result.errored] == ["robot link", "disk"]
    assert aggregate(result.rows) == {"episodes": 0, "errored": 2, "errored_agent": 0,
                                      "refused": 0}
    assert not any(finished(job) for job in jobs)
    faults.clear()
    again = evaluate(jobs)
    assert (again.ran, again.errored) == (2, [])
    assert aggregate(again.rows)["episodes"] == 2


def test_metrics_that_cannot_be_written_are_errored_not_lost(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real = eval_run.write_atomic

    def full_disk(path: Path, text: str) -> None:
        if path.name == METRICS_FILE and "paper-10-lab" in str(path):
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real(path, text)

    monkeypatch.setattr(eval_run, "write_atomic", full_disk)
    jobs = _two_jobs(tmp_path)
    result = evaluate(jobs)
    (bad,) = result.errored
    assert bad.task == "paper-10-lab" and bad.error is not None
    assert bad.error.startswith("disk: No space left on device")
    assert [finished(job) for job in jobs] == [True, False]  # the resume reruns it


# ------------------------------------------- 6. one evaluation per folder, whole results
def _lock(out: Path, pid: int, host: str | None = None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / LOCK_FILE).write_text(json.dumps({"pid": pid, "host": host or socket.gethostname(),
                                             "started": "2026-01-01T00:00:00"}))


def test_a_held_lock_refuses_naming_its_holder_and_a_stale_one_is_taken_over(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "results"
    holder = subprocess.Popen(["sleep", "60"])
    try:
        _lock(out, holder.pid)
        assert _eval(out) == 2
        err = capsys.readouterr().err
        assert f"another evaluation is running in {out} (pid {holder.pid} on " in err
        assert "started 2026-01-01T00:00:00" in err and "Traceback" not in err
        assert not (out / "episodes").exists()
    finally:
        holder.kill()
        holder.wait()
    _lock(out, holder.pid)  # its process is gone now: a stale lock
    assert _eval(out) == 0
    assert not (out / LOCK_FILE).exists()  # released at the end
    (out / LOCK_FILE).write_text('{"pid": 12', encoding="utf-8")  # unreadable: stale too
    assert _eval(out) == 0 and not (out / LOCK_FILE).exists()
    _lock(out, 1, host="another-host")  # another machine's: its pid cannot be checked here
    assert _eval(out) == 2
    assert "pid 1 on another-host" in capsys.readouterr().err


def test_corrupt_and_partial_results_are_rerun_without_a_traceback(cli: Cli,
                                                                   tmp_path: Path) -> None:
    out = tmp_path / "results"
    assert _eval(out) == 0
    first, second = _metrics_files(out)
    first.write_text('{"run_dir": "x", "task"', encoding="utf-8")  # torn mid-write
    second.write_text("", encoding="utf-8")
    (first.parent / "episode.jsonl").write_text("{oops\n", encoding="utf-8")
    rerun = cli([*BRAINNAV, "eval", *SMALL, "--out", str(out)], tmp_path)
    stderr = rerun.stderr
    assert rerun.returncode == 0, stderr
    assert "ran 2 episodes (0 already done)" in stderr and "Traceback" not in stderr
    for path in (first, second):
        assert json.loads(path.read_text())["error"] is None


@pytest.fixture
def spawned() -> Any:
    """spawn(), and whatever it started killed at the end if a test left it running."""
    started: list[subprocess.Popen[str]] = []

    def start(command: list[str]) -> subprocess.Popen[str]:
        started.append(spawn(command))
        return started[-1]

    yield start
    for process in started:
        if process.poll() is None:
            process.kill()
            process.communicate()


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            found.append(int(entry.name))
    return found


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return state in ("Z", "X")


def _wait_for(condition: Any, process: subprocess.Popen[str], timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert process.poll() is None, f"the evaluation ended first: {process.communicate()}"
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def test_a_second_evaluation_of_a_running_folder_is_refused(tmp_path: Path, spawned: Any
                                                            ) -> None:
    out = tmp_path / "results"
    # Trials enough that the first evaluation cannot finish while the second starts up
    # (8 random-walk episodes once took less than a loaded CI machine's start-up of Python).
    first = spawned([*BRAINNAV, "eval", *SMALL[:2], "--limit", "8", "--trials", "40",
                     "--agents", "random", "--no-plots", "--width", "64", "--height", "48",
                     "--out", str(out)])
    try:
        _wait_for(lambda: (out / LOCK_FILE).exists(), first)
        second = subprocess.run([*BRAINNAV, "eval", *SMALL, "--out", str(out)],
                                capture_output=True, text=True, timeout=120,
                                env={**os.environ, "MUJOCO_GL": "egl"})
        assert second.returncode == 2, second.stderr
        assert f"another evaluation is running in {out} (pid {first.pid} on " \
               f"{socket.gethostname()}" in second.stderr
        assert "Traceback" not in second.stderr
        assert first.poll() is None, "the first evaluation ended before it was stopped"
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=60)
    assert first.returncode == 143
    assert not (out / LOCK_FILE).exists()


def test_sigterm_stops_the_workers_and_keeps_what_finished(cli: Cli, tmp_path: Path,
                                                          spawned: Any) -> None:
    out = tmp_path / "results"
    # 4 tasks by 2 agents: 8 episodes, 7 still to run when the first is written
    command = [*BRAINNAV, "eval", "--suite", "paper", "--limit", "4", "--agents",
               "brainnav,random", "--workers", "2", "--no-plots", "--width", "64",
               "--height", "48", "--out", str(out)]
    process = spawned(command)
    _wait_for(lambda: len(_metrics_files(out)) >= 1, process, timeout=180)
    workers = _children(process.pid)
    assert workers, "no worker processes"
    process.send_signal(signal.SIGTERM)
    begin = time.monotonic()
    _, stderr = process.communicate(timeout=60)
    took = time.monotonic() - begin
    assert process.returncode == 143, stderr
    assert "terminated (SIGTERM)" in stderr and "Traceback" not in stderr
    assert took < 15, f"the evaluation took {took:.1f} s to stop"
    deadline = time.monotonic() + 10
    while not all(_gone(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert all(_gone(pid) for pid in workers), "a worker outlived the evaluation"
    kept = _metrics_files(out)
    time.sleep(2.0)
    assert _metrics_files(out) == kept, "episodes were still written after the exit"
    assert 1 <= len(kept) < 8 and not (out / LOCK_FILE).exists()
    for path in kept:  # whole results, and they are what the resume keeps
        assert json.loads(path.read_text())["error"] is None
    resumed = cli(command, tmp_path)  # (in this process: the stopped one is what was signalled)
    assert resumed.returncode == 0, resumed.stderr
    assert f"ran {8 - len(kept)} episodes ({len(kept)} already done)" in resumed.stderr


def test_sigkill_leaves_no_worker_writing_and_the_resume_takes_over(cli: Cli, tmp_path: Path,
                                                                    spawned: Any) -> None:
    out = tmp_path / "results"
    command = [*BRAINNAV, "eval", "--suite", "paper", "--limit", "6", "--agents", "random",
               "--workers", "2", "--no-plots", "--width", "64", "--height", "48", "--out",
               str(out)]
    process = spawned(command)
    _wait_for(lambda: len(_metrics_files(out)) >= 1, process, timeout=180)
    workers = _children(process.pid)
    process.kill()  # no handler runs: the workers must notice on their own
    process.communicate(timeout=60)
    deadline = time.monotonic() + 10
    while not all(_gone(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert all(_gone(pid) for pid in workers), "an orphaned worker kept running"
    assert (out / LOCK_FILE).exists()  # left behind, naming a dead process
    resumed = cli(command, tmp_path)  # (in this process: the killed one is what was tested)
    assert resumed.returncode == 0, resumed.stderr
    assert len(_metrics_files(out)) == 6 and not (out / LOCK_FILE).exists()
