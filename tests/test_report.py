"""The episode map and the HTML report, from synthetic run folders written with EpisodeLog."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from brainnav.report.html import write_report
from brainnav.report.log import EpisodeLog, read_log
from brainnav.report.maps import Frame, draw_episode_map, layout_for, places_of, trajectory
from brainnav.sim.layout import Layout
from brainnav.types import Pose

VIEWS = ("front", "right", "back", "left")
INSTRUCTION = "Go to the blue trash can beyond the intersection & stop <there>."
DANGER = "<script>alert('x')</script>"


def _perception(heading: float) -> list[dict[str, Any]]:
    return [{"direction": index, "heading": heading + 90 * index, "walkable": index != 2,
             "free_distance": "inf" if index == 0 else 1.5, "description": f"{view} view",
             "objects": [{"category": "trash_can", "colour": "blue", "name": None,
                          "distance": 2.4, "bearing": -12.0, "label": "blue bin"}]}
            for index, view in enumerate(VIEWS)]


def _map(step: int) -> dict[str, Any]:
    places = [{"id": i, "x": 0.0, "y": 0.5 * i, "heading_to": [0.0], "visited": i <= step}
              for i in range(step + 2)]
    places.append({"id": 99, "x": 0.8, "y": 0.5 * step, "heading_to": [], "visited": False})
    edges = [[i, i + 1, "motion" if i < step else "perception"] for i in range(step + 1)]
    edges.append([step, 99, "blocked"])
    return {"places": places, "edges": edges, "current": step}


def _decision(step: int) -> dict[str, Any]:
    thought = f"thought {step}: the bin is ahead" + (f" {DANGER}" if step == 1 else "")
    return {"thought": thought, "plan": ["go forward", "stop at the bin"],
            "action": {"kind": "move", "place": step + 1, "path": []},
            "commands": ["forward"], "subgoal_index": 0}


def _step(log: EpisodeLog, step: int, rng: np.random.Generator, true: bool,
          replay: bool = False) -> None:
    images = {v: log.save_image(step, v, rng.integers(0, 255, (24, 32, 3), dtype=np.uint8))
              for v in VIEWS}
    pose = {"x": 0.0, "y": 0.5 * step, "heading": 0.0}
    true_pose = {"x": 0.05, "y": 0.2 + 0.5 * step, "heading": 2.0} if true else None
    after = {"x": 0.0, "y": 0.5 * step + 0.5, "heading": 0.0}
    after_true = {"x": 0.05, "y": 0.7 + 0.5 * step, "heading": 2.0} if true else None
    log.write("step", step=step, time=2.0 * step, place=step, pose=pose, true_pose=true_pose,
              images=images, perception=_perception(0.0), map=_map(step),
              recall=f"recall at step {step}", decision=None if replay else _decision(step),
              motion=[{"action": "forward", "collided": step == 2, "obstacle": "box" if
                       step == 2 else None, "distance_moved": 0.5, "angle_turned": 0.0,
                       "pose": after, "true_pose": after_true}],
              reused_experience=replay, model_calls=[])


def make_run(run_dir: Path, *, scene: str | None = "lab", start: bool = True,
             finish: bool = True, steps: int = 3, robot: str = "sim") -> Path:
    rng = np.random.default_rng(0)
    with EpisodeLog(run_dir) as log:
        log.header(id="ep-1", instruction=INSTRUCTION, scene=scene, robot=robot,
                   brain="rules", task=None,
                   goals=[{"kind": "object", "x": 0.0, "y": 4.4, "label": "blue trash can",
                           "radius": 1.0}, {"kind": "point", "x": 1.0, "y": 2.0,
                                            "radius": 0.5}],
                   subgoals=["go to the intersection", "go to the blue trash can"],
                   start_true_pose={"x": 0.0, "y": 0.2, "heading": 0.0} if start else None,
                   config={})
        for step in range(steps):
            _step(log, step, rng, true=start, replay=step == steps - 1 and steps > 1)
            if step == 1:
                log.event(step, "error", "model timed out <retrying>")
        if finish:
            log.write("summary", success=True, navigation_error=0.4, steps=steps,
                      path_length=1.5, stopped=True, reused_experience=False, decision_calls=2)
    return run_dir


def check_png(path: Path) -> None:
    assert path.is_file()
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert image.width >= 300 and image.height >= 300


def test_layout_for_scene_none_unknown_and_real_robot(tmp_path: Path) -> None:
    assert isinstance(layout_for(read_log(make_run(tmp_path / "a", steps=1))), Layout)
    assert layout_for(read_log(make_run(tmp_path / "b", scene=None, steps=1))) is None
    assert layout_for(read_log(make_run(tmp_path / "c", scene="no-such-scene", steps=1))) is None
    assert layout_for(read_log(make_run(tmp_path / "d", robot="limo", steps=1))) is None
    assert layout_for([]) is None


def test_frame_carries_odometry_into_the_scene() -> None:
    frame = Frame(Pose(1.0, 2.0, 90.0))  # facing +x in the scene
    x, y = frame.point(0.0, 1.0)  # one metre ahead in odometry
    assert (x, y) == pytest.approx((2.0, 2.0))
    assert frame.pose(Pose(0.0, 0.0, 0.0)).heading == pytest.approx(90.0)
    assert Frame(None).point(0.3, 0.4) == pytest.approx((0.3, 0.4))


def test_trajectory_ends_where_the_last_motion_did(tmp_path: Path) -> None:
    steps = [r for r in read_log(make_run(tmp_path / "run")) if r["type"] == "step"]
    poses = trajectory(steps, "pose")
    assert len(poses) == len(steps) + 1
    assert poses[-1].y == pytest.approx(1.5)


@pytest.mark.parametrize(("scene", "start"), [("lab", True), (None, True), ("lab", False)])
def test_map_png(tmp_path: Path, scene: str | None, start: bool) -> None:
    records = read_log(make_run(tmp_path / "run", scene=scene, start=start))
    path = draw_episode_map(records, tmp_path / "run" / "map.png", layout_for(records))
    check_png(path)
    # a folder is accepted as well
    assert draw_episode_map(records, tmp_path / "run").name == "map.png"


def test_map_without_steps(tmp_path: Path) -> None:
    records = read_log(make_run(tmp_path / "run", steps=0, finish=False))
    check_png(draw_episode_map(records, tmp_path / "map.png", layout_for(records)))


def _read_report(run_dir: Path) -> str:
    path = write_report(run_dir)
    assert path == run_dir / "report.html"
    return path.read_text(encoding="utf-8")


def test_report_is_self_contained(tmp_path: Path) -> None:
    run = make_run(tmp_path / "run")
    text = _read_report(run)
    check_png(run / "map.png")  # drawn because it was missing
    assert text.count("data:image/jpeg;base64,") == 3 * len(VIEWS)
    assert "data:image/png;base64," in text  # the map
    assert 'src="images/' not in text and "images/step" not in text
    assert not re.search(r"https?://", text)
    assert "<link" not in text and "<script" not in text.lower()


def test_report_content_and_escaping(tmp_path: Path) -> None:
    text = _read_report(make_run(tmp_path / "run"))
    assert "Go to the blue trash can beyond the intersection &amp; stop &lt;there&gt;." in text
    assert "thought 0: the bin is ahead" in text and "thought 1: the bin is ahead" in text
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;" in text
    assert "model timed out &lt;retrying&gt;" in text
    assert "replayed from experience" in text  # the last step has no decision
    assert 'class="collided"' in text and "collided with box" in text
    assert "go to the blue trash can" in text
    assert "navigation error" in text and "did not finish" not in text
    for view in VIEWS:
        assert f'<div class="label">{view}</div>' in text


def test_report_of_a_killed_run_with_missing_images(tmp_path: Path) -> None:
    run = make_run(tmp_path / "run", scene=None, start=False, finish=False)
    (run / "images" / "step001_back.jpg").unlink()
    text = _read_report(run)
    assert "episode did not finish" in text
    assert "image missing" in text
    assert text.count("data:image/jpeg;base64,") == 3 * len(VIEWS) - 1


def test_report_keeps_an_existing_map(tmp_path: Path) -> None:
    run = make_run(tmp_path / "run")
    Image.new("RGB", (320, 320), "white").save(run / "map.png")
    before = (run / "map.png").read_bytes()
    _read_report(run)
    assert (run / "map.png").read_bytes() == before


def test_places_without_positions_are_left_out() -> None:
    places = places_of({"places": [{"id": 1, "x": None, "y": None, "visited": True},
                                   {"id": 2, "position": [1.0, 2.0], "visited": False},
                                   [3, 0.5, 0.5, [], True]]})
    assert [(p.id, p.x, p.visited) for p in places] == [("2", 1.0, False), ("3", 0.5, True)]
