"""The Rerun recording of an episode: written beside every run with the view extra, rebuilt by
`brainnav view RUN_DIR`, read back and checked with Rerun's own loader (rerun.chunk) and
`rerun rrd verify`."""

from __future__ import annotations

import json
import logging
import sys
from pathlib import Path

import numpy as np
import pytest

from brainnav.cli.main import main
from brainnav.episode import (
    DecisionRecord,
    EpisodeHeader,
    EpisodeSummary,
    EpisodeWriter,
    GoalRecord,
    MapChange,
    ModelCall,
    MotionRecord,
    PoseRecord,
    StepRecord,
    ViewRecord,
    read_episode,
)
from brainnav.viewer import RECORDING_NAME
from brainnav.viewer.placement import bearing_column, floor_row

VIEWS = ("front", "right", "back", "left")


@pytest.fixture(autouse=True)
def _no_analytics(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("RERUN_ANALYTICS", "off")


def _rerun() -> None:
    pytest.importorskip("rerun", reason="the view extra (rerun-sdk) is not installed")


def _contents(path: Path):  # type: ignore[no-untyped-def]
    from brainnav.viewer.contents import read_contents, verify

    assert "verified without error" in verify(path)
    return read_contents(path)


def _run(tmp_path: Path, *extra: str, steps: int = 3) -> Path:
    out = tmp_path / "run"
    assert main(["run", "--task", "paper-1", "--max-steps", str(steps), "--no-experience",
                 "--width", "96", "--height", "72", "--out", str(out), *extra]) == 0
    return out


# ------------------------------------------------------------------------------ geometry
def test_bearing_column_and_floor_row() -> None:
    assert bearing_column(0.0, 320, 71.0) == pytest.approx(160.0)
    assert bearing_column(35.5, 320, 71.0) == pytest.approx(320.0)
    assert bearing_column(-35.5, 320, 71.0) == pytest.approx(0.0)
    assert bearing_column(40.0, 320, 71.0) is None  # outside the field of view
    assert bearing_column(10.0, 320, 71.0) > 160.0  # clockwise is to the right
    assert floor_row(None, (320, 240), 71.0, 0.23) == 120.0
    near, far = (floor_row(d, (320, 240), 71.0, 0.23) for d in (1.0, 4.0))
    assert 120.0 < far < near <= 239.0  # nearer things meet the floor lower in the image


# ------------------------------------------------------------------------- a real run
@pytest.mark.slow  # a MuJoCo world
def test_a_run_saves_a_recording_rerun_loads(tmp_path: Path) -> None:
    _rerun()
    out = _run(tmp_path)
    path = out / RECORDING_NAME
    contents = _contents(path)
    episode = read_episode(out)
    assert contents.steps == tuple(s.step for s in episode.steps) == (0, 1, 2)
    for view in VIEWS:
        assert {f"views/{view}/image", f"views/{view}/objects"} <= contents.entities
    assert {"map/places", "map/edges/perception", "map/edges/motion", "map/edges/blocked",
            "map/candidates", "map/robot", "map/goals", "map/floor/walls",
            "map/trajectory/odometry", "map/trajectory/true", "decision", "perception",
            "episode", "summary", "timings/sense", "timings/decide",
            "timings/motion"} <= contents.entities
    assert (out / "report.html").exists()  # the other reports are still written


@pytest.mark.slow  # a MuJoCo world
def test_view_save_rebuilds_the_recording_of_a_run(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    _rerun()
    out = _run(tmp_path, "--json", steps=2)
    capsys.readouterr()
    saved = tmp_path / "again.rrd"
    assert main(["view", str(out), "--save", str(saved)]) == 0
    assert f"wrote {saved}: 2 steps" in capsys.readouterr().out
    rebuilt, live = _contents(saved), _contents(out / RECORDING_NAME)
    assert rebuilt.entities == live.entities and rebuilt.steps == live.steps


# --------------------------------------------------------------- synthetic run folders
def _call(step: int) -> ModelCall:
    return ModelCall(purpose="decision", model="gpt-4o", prompt=f"[user] step {step}: where?",
                     raw_reply='{"action": "forward"}', parsed_reply={"action": "forward"},
                     prompt_tokens=120, completion_tokens=9, latency_s=0.4, cost_usd=0.001)


def _write_run(run_dir: Path, *, robot: str, truth: bool, steps: int = 3,
               calls: bool = True) -> Path:
    rng = np.random.default_rng(0)
    start = PoseRecord(x=1.0, y=0.5, heading=90.0) if truth else None
    with EpisodeWriter(run_dir) as log:
        log.write_header(EpisodeHeader(
            instruction="Find the blue trash can", robot=robot, start_true_pose=start,
            goals=(GoalRecord(kind="object", x=3.0, y=0.5, label="blue trash can"),)
            if truth else (),
            configs={"robot": {"type": robot, "hfov": 60.0, "camera_height": 0.2}}))
        for step in range(steps):
            images = {v: log.save_image(step, v, rng.integers(0, 255, (48, 64, 3),
                                                              dtype=np.uint8)) for v in VIEWS}
            views = tuple(ViewRecord.model_validate(
                {"direction": d, "heading": 90.0 * d, "walkable": True, "free_distance": 2.0,
                 "objects": [{"category": "trash_can", "colour": "blue", "distance": 2.0,
                              "bearing": 5.0}] if d == 0 else []}) for d in range(4))
            change = MapChange.model_validate(
                {"current": step, "heading": 0.0, "pose": {"x": 0.0, "y": 0.5 * step},
                 "places": [{"id": step, "position": [0.0, 0.5 * step], "visited": True}],
                 "edges": [{"a": step - 1, "b": step, "kind": "motion"}] if step else [],
                 "candidates": [{"direction": 0, "place": step + 1, "heading": 0.0,
                                 "walkable": True, "free_distance": 2.0, "visited": False,
                                 "position": [0.0, 0.5 * step + 0.5]}]})
            log.write_step(StepRecord(
                step=step, time=1.5 * step, place=step, pose=PoseRecord(x=0.0, y=0.5 * step),
                true_pose=PoseRecord(x=1.0 + 0.5 * step, y=0.5, heading=90.0) if truth
                else None, images=images, perception=views, map=change,
                decision=DecisionRecord.model_validate(
                    {"thought": f"the bin is ahead ({step})", "plan": ["go to the bin"],
                     "action": {"kind": "move", "place": step + 1}, "commands": ["forward"]}),
                motion=(MotionRecord(action="forward", pose=PoseRecord(x=0.0, y=0.5 * step + 0.5),
                                     distance_moved=0.5),),
                timings={"sense": 0.01, "decide": 0.4, "motion": 1.0},
                model_calls=(_call(step),) if calls and step != 1 else ()))
        log.event(steps - 1, "error", "the model timed out once")
        log.write_summary(EpisodeSummary(run_dir=str(run_dir), instruction="x", steps=steps,
                                         path_length=1.5, stopped=True, reason="stopped"))
    return run_dir


@pytest.mark.slow  # a subprocess
@pytest.mark.parametrize("robot", ["limo", "ros2"])
def test_a_real_robot_run_draws_in_the_odometry_frame(tmp_path: Path, robot: str) -> None:
    _rerun()
    run_dir = _write_run(tmp_path / "run", robot=robot, truth=False)
    saved = tmp_path / "limo.rrd"
    assert main(["view", str(run_dir), "--save", str(saved)]) == 0
    contents = _contents(saved)
    assert contents.steps == (0, 1, 2)
    assert {"map/places", "map/robot", "map/trajectory/odometry", "views/front/objects",
            "model/decision/prompt", "model/decision/reply", "events",
            "timings/model_latency"} <= contents.entities
    # no ground truth: nothing of the scene frame is drawn
    assert not {"map/trajectory/true", "map/goals", "map/floor/walls"} & contents.entities


def test_model_calls_and_marks_are_logged_per_step(tmp_path: Path) -> None:
    _rerun()
    import rerun as rr

    from brainnav.viewer.logger import EpisodeLogger

    run_dir = _write_run(tmp_path / "run", robot="sim", truth=True)
    episode = read_episode(run_dir)
    rec = rr.RecordingStream("brainnav-test")
    saved = tmp_path / "marks.rrd"
    rec.save(str(saved))
    logger = EpisodeLogger(rec, run_dir)
    logger.header(episode.header)
    for step in episode.steps:
        logger.step(step)
    rec.flush()
    rec.disconnect()
    from rerun.chunk import RrdReader

    texts: dict[int, str] = {}
    marks: list[float] = []
    for chunk in RrdReader(str(saved)).store().stream():
        batch = chunk.to_record_batch()
        if chunk.entity_path == "/model/decision/prompt":
            column = next(n for n in batch.column_names if n.endswith("TextDocument:text"))
            for step, text in zip(batch.column("step").to_pylist(),
                                  batch.column(column).to_pylist(), strict=True):
                texts[step] = text[0]
        if chunk.entity_path == "/views/front/objects":
            column = next(n for n in batch.column_names if n.endswith("positions"))
            marks += [p[0] for row in batch.column(column).to_pylist() for p in row]
    assert "step 0: where?" in texts[0] and "step 2: where?" in texts[2]
    assert "no decision call at step 1" in texts[1]  # no stale prompt at a step without one
    assert marks and all(marks[0] == pytest.approx(m) for m in marks)
    assert marks[0] == pytest.approx(bearing_column(5.0, 64, 60.0))  # the header's hfov


# --------------------------------------------------------------------- failure paths
@pytest.mark.slow  # a MuJoCo world
def test_a_run_without_the_extra_works_and_writes_no_recording(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun now raises ImportError
    out = _run(tmp_path, steps=2)
    assert (out / "report.html").exists() and not (out / RECORDING_NAME).exists()
    assert main(["run", "--task", "paper-1", "--view", "--out", str(tmp_path / "b")]) == 1
    err = capsys.readouterr().err
    assert "pip install 'brainnav[view]'" in err and not (tmp_path / "b").exists()
    assert main(["view", str(out)]) == 1


@pytest.mark.slow  # a MuJoCo world
def test_a_failing_recording_never_fails_the_run(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch,
                                                 caplog: pytest.LogCaptureFixture) -> None:
    _rerun()
    from brainnav.viewer import logger

    def broken(self: object, record: object) -> None:
        raise RuntimeError("viewer exploded")

    monkeypatch.setattr(logger.EpisodeLogger, "step", broken)
    with caplog.at_level(logging.WARNING, logger="brainnav.viewer"):
        out = _run(tmp_path, steps=3)
    warnings = [r for r in caplog.records if "viewer exploded" in r.getMessage()]
    assert len(warnings) == 1  # one warning, not one per step
    summary = json.loads((out / "episode.jsonl").read_text().splitlines()[-1])
    assert summary["type"] == "summary" and summary["steps"] == 3


def test_view_of_a_folder_without_a_log_exits_2(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    _rerun()
    assert main(["view", str(tmp_path), "--save", str(tmp_path / "x.rrd")]) == 2
    assert "holds no episode log" in capsys.readouterr().err
    assert not (tmp_path / "x.rrd").exists()


@pytest.mark.slow  # a subprocess
def test_a_limo_run_records_the_same_way(tmp_path: Path) -> None:
    _rerun()
    pytest.importorskip("serial")
    from brainnav import RunOptions
    from brainnav.robots.limo_protocol import FakeChassis
    from brainnav.run.runner import run_episode

    out = tmp_path / "run"
    with FakeChassis() as chassis:
        # blind perception: a Limo's observations carry no simulator truth to read
        options = RunOptions(robot="limo", perception="blind", max_steps=1, out=out,
                             experience=False,
                             extras={"robot": {"port": chassis.port, "camera": "synthetic",
                                               "width": 64, "height": 48,
                                               "angular_speed": 2.5, "max_angular": 2.5,
                                               "linear_speed": 1.0, "max_linear": 1.0}})
        summary = run_episode("Find a blue trash can", options)
    contents = _contents(out / RECORDING_NAME)
    assert contents.steps == tuple(range(summary.steps)) and summary.steps >= 1
    assert {"views/front/image", "map/places", "map/robot", "map/trajectory/odometry",
            "decision", "summary"} <= contents.entities
    assert "map/floor/walls" not in contents.entities  # no scene: the odometry frame


@pytest.mark.slow  # a server
def test_a_model_backed_run_records_its_prompts_and_replies(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _rerun()
    from brainnav.models.demo import brainnav_script
    from brainnav.models.scripted import ScriptedServer

    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-viewer-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")
    out = tmp_path / "run"
    with ScriptedServer(brainnav_script()) as server:
        assert main(["run", "--task", "paper-1", "--brain", "llm", "--width", "64",
                     "--height", "48", "--no-experience", "--max-steps", "3", "--out", str(out),
                     "--base-url", server.base_url, "--model-backoff", "0.01"]) == 0
    contents = _contents(out / RECORDING_NAME)
    assert contents.steps == (0, 1, 2)
    assert {"model/plan/prompt", "model/perception/prompt", "model/perception/reply",
            "model/decision/prompt", "model/decision/reply",
            "timings/model_latency"} <= contents.entities
