"""One episode folder read back: the true trajectory, the scene, and its metrics.

Only the log (``episode.jsonl``), the scene it names (or the ``scene.yaml`` a task wrote beside
it) and the evaluation's ``job.json`` (which agent variant and trial ran it) are read.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from brainnav.eval import metrics as m
from brainnav.goals import Goal, judge
from brainnav.report.log import read_log
from brainnav.sim.layout import Layout, resolve
from brainnav.types import Pose

JOB_FILE = "job.json"
SCENE_FILE = "scene.yaml"
INTERACTION_SETTINGS = {"follow_radius": 2.0, "min_points": 3, "min_share": 0.8}


@functools.lru_cache(maxsize=32)
def _layout_from(key: str, text: str | None) -> Layout:
    """Layouts cached by scene name or file content, so geometry is built once per scene."""
    from brainnav.sim.loader import load_scene, parse_scene

    if text is not None:
        import yaml

        return resolve(parse_scene(yaml.safe_load(text), key))
    return resolve(load_scene(key))


def _pose(value: Any) -> Pose | None:
    if not isinstance(value, dict):
        return None
    return Pose(float(value["x"]), float(value["y"]), float(value.get("heading", 0.0)))


@dataclass
class EpisodeRecord:
    run_dir: Path
    header: dict[str, Any]
    steps: list[dict[str, Any]]
    summary: dict[str, Any] | None
    job: dict[str, Any]

    # ------------------------------------------------------------------ trajectory
    @property
    def start(self) -> Pose | None:
        return _pose(self.header.get("start_true_pose"))

    def goals(self) -> tuple[Goal, ...]:
        return tuple(Goal.from_dict(g) for g in self.header.get("goals") or ())

    def trajectory(self) -> tuple[np.ndarray, list[dict[str, Any]], list[str]]:
        """True positions (start, then after every motion), the dynamic objects' positions at
        each of them (as logged at the end of each step) and the actions carried out."""
        start = self.start
        points = [(start.x, start.y)] if start else []
        dynamic: list[dict[str, Any]] = [{}] if start else []
        actions: list[str] = []
        for step in self.steps:
            for motion in step.get("motion") or ():
                actions.append(motion.get("action"))
                pose = _pose(motion.get("true_pose"))
                if pose is not None:
                    points.append((pose.x, pose.y))
                    dynamic.append(step.get("dynamic") or {})
        return np.array(points, dtype=float).reshape(-1, 2), dynamic, actions

    def places(self, step_length: float = 0.5) -> list[Any]:
        """Where the robot sensed, as cells of ``step_length`` in the start frame (true poses),
        or the map's place ids when there is no ground truth (a real robot)."""
        start = self.start
        poses = [_pose(s.get("true_pose")) for s in self.steps]
        if start is None or any(p is None for p in poses):
            return [s.get("place") for s in self.steps]
        points, _, _ = self.trajectory()
        if len(points):
            poses.append(Pose(float(points[-1, 0]), float(points[-1, 1])))
        cells = []
        for pose in poses:
            assert pose is not None
            local = pose.relative_to(start)
            cells.append((round(local.x / step_length), round(local.y / step_length)))
        return cells

    def layout(self) -> Layout | None:
        local = self.run_dir / SCENE_FILE
        if local.exists():
            return _layout_from(str(local), local.read_text(encoding="utf-8"))
        scene = self.header.get("scene")
        if not scene:
            return None
        try:
            return _layout_from(str(scene), None)
        except Exception:  # a scene that cannot be loaded any more: no geodesic metrics
            return None

    # --------------------------------------------------------------------- metrics
    def _usage(self) -> tuple[int, int, float]:
        calls, tokens, cost = 0, 0, 0.0
        for step in self.steps:
            for call in step.get("model_calls") or ():
                calls += 1
                tokens += int(call.get("prompt_tokens") or 0)
                tokens += int(call.get("completion_tokens") or 0)
                cost += float(call.get("cost_usd") or 0.0)
        return calls, tokens, cost

    def _follow(self, goals: tuple[Goal, ...], points: np.ndarray,
                dynamic: list[dict[str, Any]], stopped: bool) -> tuple[bool, float]:
        goal = goals[-1]
        person = np.array([d.get(goal.object_id, (goal.x, goal.y))[:2] for d in dynamic],
                          dtype=float).reshape(-1, 2)
        ok = m.follow_success(points, person, goal.radius, stopped=stopped,
                              **INTERACTION_SETTINGS)  # type: ignore[arg-type]
        gap = np.maximum(np.linalg.norm(points - person, axis=1) - m.PERSON_RADIUS, 0.0)
        close = np.flatnonzero(gap <= goal.radius)
        rate = (float(np.mean(gap[close[0]:] <= INTERACTION_SETTINGS["follow_radius"]))
                if len(close) else 0.0)
        return ok, rate

    def _outcome(self, goals: tuple[Goal, ...], points: np.ndarray,
                 dynamic: list[dict[str, Any]], actions: list[str],
                 stopped: bool) -> tuple[bool, bool, float, float, tuple[bool, ...]]:
        """success, oracle success, NE, follow rate, reached."""
        if not goals or len(points) == 0:
            return False, False, math.inf, math.nan, ()
        positions = [(float(x), float(y)) for x, y in points]
        outcome = judge(goals, positions, stopped, actions, dynamic)
        ok, follow = outcome.success, math.nan
        if goals[-1].kind == "person":
            ok, follow = self._follow(goals, points, dynamic, stopped)
        return ok, all(outcome.reached), outcome.navigation_error, follow, outcome.reached

    def metrics(self, trial: int | None = None) -> EpisodeMetrics:
        header, summary = self.header, self.summary or {}
        goals = self.goals()
        points, dynamic, actions = self.trajectory()
        stopped = bool(summary.get("stopped", False))
        ok, reached_all, error, follow, reached = self._outcome(goals, points, dynamic,
                                                                actions, stopped)
        length = m.trajectory_length(points)
        shortest, reference = math.nan, np.zeros((0, 2))
        layout, start = self.layout(), self.start
        if layout is not None and start is not None and goals:
            from brainnav.eval.reference import reference_path

            shortest, reference = reference_path(layout, start, goals)
        spacing = 0.5
        path_d, ref_d = m.densify(points, spacing), m.densify(reference, spacing)
        nd = m.ndtw(path_d, ref_d) if len(ref_d) else math.nan
        calls, tokens, cost = self._usage()
        return m.EpisodeMetrics(
            run_dir=str(self.run_dir), task=header.get("task") or self.job.get("task"),
            category=header.get("category") or self.job.get("category"),
            scene=header.get("task_scene") or header.get("scene"),
            agent=self.job.get("agent") or header.get("agent") or "?",
            trial=int(self.job.get("trial", trial or 0)), seed=int(header.get("seed") or 0),
            hallucination=float(header.get("hallucination") or 0.0),
            success=ok, oracle_success=reached_all, navigation_error=error,
            steps=len(self.steps), path_length=length, shortest_length=shortest,
            spl=m.spl(ok, shortest, length) if math.isfinite(shortest) else math.nan,
            ndtw=nd, sdtw=nd * ok if math.isfinite(nd) else math.nan,
            backtracked=m.revisits(self.places()),
            collisions=sum(bool(mo.get("collided")) for s in self.steps
                           for mo in s.get("motion") or ()),
            decision_calls=int(summary.get("decision_calls") or 0), model_calls=calls,
            tokens=tokens, cost=cost,
            wall_time=sum(sum((s.get("timings") or {}).values()) for s in self.steps),
            stopped=stopped, reason=str(summary.get("reason", "unfinished")),
            finished=self.summary is not None, follow_rate=follow, reached=reached)


EpisodeMetrics = m.EpisodeMetrics


def read_episode(run_dir: str | Path) -> EpisodeRecord:
    run_dir = Path(run_dir)
    records = read_log(run_dir) if (run_dir / "episode.jsonl").exists() else []
    header = next((r for r in records if r.get("type") == "episode"), {})
    steps = [r for r in records if r.get("type") == "step"]
    summary = next((r for r in records if r.get("type") == "summary"), None)
    job_path = run_dir / JOB_FILE
    job = json.loads(job_path.read_text(encoding="utf-8")) if job_path.exists() else {}
    return EpisodeRecord(run_dir, header, steps, summary, job)
