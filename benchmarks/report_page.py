"""What a 200-step episode's report costs: writing it, its weight, opening it, and its video.

Writes a synthetic 200-step run in the lab scene (a serpentine walk over a grid of places, four
320 x 240 views a step, a decision and a model call with a 3 kB prompt each step) and prints:
seconds to draw the per-step maps and write report.html, the page's own bytes, the bytes a
browser fetches to show the first step (images are lazy), the run folder's size, the load time
in headless Chromium (navigation start to the load event, by the page's own clock) and
seconds per step to write episode.mp4 once the maps exist.

    python benchmarks/report_page.py [--steps 200]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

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
)
from brainnav.report.html import write_report
from brainnav.report.video import write_video
from brainnav.testing.browser import check_page, find_chromium

VIEWS = ("front", "right", "back", "left")
LOAD_TIME = ("(function () { var t = performance.getEntriesByType('navigation')[0];"
             " return t ? t.loadEventStart - t.startTime : null; })()")


def _image(rng: np.random.Generator) -> np.ndarray:
    """A smooth picture (it compresses like a rendered view, unlike noise)."""
    y, x = np.mgrid[0:240, 0:320]
    base = rng.integers(0, 255, 3)
    return ((np.stack([x, y, x + y], axis=-1) * 0.3 + base) % 255).astype(np.uint8)


def _position(step: int) -> tuple[float, float]:
    """A serpentine walk over 0.5 m cells inside the lab (-3.5..3.5 x -0.5..4.5)."""
    row, col = divmod(step, 15)
    x = -3.5 + 0.5 * (col if row % 2 == 0 else 14 - col)
    return x, -0.5 + 0.5 * (row % 11)


def write_run(run_dir: Path, steps: int) -> None:
    rng = np.random.default_rng(0)
    prompt = "[system]\n" + "You are the prefrontal decision center. " * 80
    with EpisodeWriter(run_dir) as log:
        log.write_header(EpisodeHeader(
            instruction="Explore the lab and find the purple unicorn.", robot="sim",
            scene="lab", subgoals=("explore the lab", "go to the purple unicorn"),
            goals=(GoalRecord(kind="object", label="purple unicorn", x=3.0, y=4.0),),
            start_true_pose=PoseRecord(x=0.0, y=0.0)))
        for step in range(steps):
            x, y = _position(step)
            places = [{"id": step, "position": (x, y), "visited": True},
                      {"id": 10_000 + step, "position": (x, y + 0.5), "visited": False}]
            edges = [{"a": step - 1, "b": step, "kind": "motion"}] if step else []
            change = MapChange.model_validate({"current": step, "heading": 0.0,
                                               "pose": {"x": x, "y": y}, "places": places,
                                               "edges": edges})
            images = {v: log.save_image(step, v, _image(rng)) for v in VIEWS}
            call = ModelCall(purpose="decision", model="gpt-4o", requests=1, replies=1,
                             prompt_tokens=900, completion_tokens=60, latency_s=1.2,
                             cost_usd=0.003, prompt=prompt, raw_reply='{"action": "move"}',
                             parsed_reply={"action": "move"})
            perception = tuple(ViewRecord(direction=i, heading=90.0 * i, walkable=True,
                                          free_distance=2.0, description=f"{v} view")
                               for i, v in enumerate(VIEWS))
            decision = DecisionRecord.model_validate(
                {"thought": "Nothing purple yet; I keep exploring.", "plan": ["explore"],
                 "action": {"kind": "move", "place": step + 1}, "commands": ["forward"]})
            nx, ny = _position(step + 1)
            log.write_step(StepRecord(
                step=step, time=2.0 * step, place=step, pose=PoseRecord(x=x, y=y),
                true_pose=PoseRecord(x=x, y=y), images=images, perception=perception,
                map=change, decision=decision, model_calls=(call,),
                motion=(MotionRecord(action="forward", pose=PoseRecord(x=nx, y=ny),
                                     distance_moved=0.5, duration=1.0),)))
        log.write_summary(EpisodeSummary(
            run_dir=str(run_dir), instruction="explore", steps=steps, path_length=0.5 * steps,
            stopped=False, reason="step budget", success=False, navigation_error=3.2,
            model_calls=steps, prompt_tokens=900 * steps, completion_tokens=60 * steps,
            model_cost_usd=0.003 * steps))


def folder_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        write_run(run, args.steps)
        started = time.perf_counter()
        page = write_report(run)
        report_s = time.perf_counter() - started
        first = [run / "map.png", run / "maps/step000.png",
                 *(run / f"images/step000_{v}.jpg" for v in VIEWS)]
        figures = {"steps": args.steps,
                   "report_s (maps + page)": round(report_s, 1),
                   "per_step_map_s": round(report_s / args.steps, 3),
                   "page_kB": round(page.stat().st_size / 1024),
                   "first_view_kB (page + step 0's images)":
                       round((page.stat().st_size + sum(p.stat().st_size for p in first))
                             / 1024),
                   "run_folder_MB": round(folder_bytes(run) / 2**20, 1)}
        if find_chromium():
            # the load event as the page measures it (images are lazy: only the shown step's)
            page_copy = run / "report-timed.html"
            page_copy.write_text(page.read_text(encoding="utf-8"), encoding="utf-8")
            loads = [check_page(page_copy, Path(tmp) / f"chromium{i}", check_js=LOAD_TIME)
                     for i in range(3)]
            figures["chromium_load_ms (best of 3)"] = round(min(r.check for r in loads))
        started = time.perf_counter()
        write_video(run)
        figures["video_s_per_step (maps drawn)"] = round(
            (time.perf_counter() - started) / args.steps, 3)
        figures["video_MB"] = round((run / "episode.mp4").stat().st_size / 2**20, 2)
        print(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
