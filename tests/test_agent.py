from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from brainnav import RunOptions
from brainnav.agent.loop import Agent
from brainnav.compose import Composer, resolve
from brainnav.episode import EpisodeWriter, StepRecord, read_episode
from brainnav.errors import RobotConnectionError
from brainnav.language import parse_instruction
from brainnav.memory import ExperienceStore
from brainnav.robots.sim import SimRobot
from brainnav.run.runner import build_agent, run_episode
from brainnav.scene.settings import SimConfig
from brainnav.tasks.task import BUILTIN_TASKS
from brainnav.types import Observation
from quick_runs import in_process

pytestmark = pytest.mark.slow  # episodes in the simulator

FAST = {"width": 64, "height": 48}


@pytest.mark.parametrize("task", [t.id for t in BUILTIN_TASKS])
def test_every_builtin_task_reaches_its_goal(task: str, tmp_path: Path) -> None:
    summary = run_episode(None, RunOptions(task=task, out=tmp_path / task,
                                           experience=False, reports=False, **FAST))
    assert summary.success, summary
    assert summary.stopped and summary.navigation_error is not None
    assert summary.navigation_error <= 1.0
    episode = read_episode(tmp_path / task)
    assert episode.summary == summary and not episode.truncated
    assert len(episode.steps) == summary.steps and all(s.decision for s in episode.steps)


def test_second_identical_run_replays_without_reasoning(tmp_path: Path) -> None:
    options = dict(task="case-study", memory=tmp_path / "memory.sqlite", reports=False,
                   **FAST)
    first = run_episode(None, RunOptions(out=tmp_path / "first", **options))
    assert first.success and not first.reused_experience and first.decision_calls > 0
    assert len(ExperienceStore(tmp_path / "memory.sqlite").all()) == 1
    second = run_episode(None, RunOptions(out=tmp_path / "second", **options))
    assert second.reused_experience and second.decision_calls == 0
    assert second.success and second.navigation_error == pytest.approx(
        first.navigation_error, abs=0.05)
    episode = read_episode(tmp_path / "second")
    assert any(e.kind == "replay" for e in episode.events)
    assert all(s.reused_experience and s.decision is None for s in episode.steps)
    # the maps stay consistent: the replayed places are visited places of the map
    final_map = episode.map_at(-1)
    visited = {p.id for p in final_map.places if p.visited}
    assert final_map.current in visited and len(visited) >= 2


@pytest.mark.parametrize("task", ["paper-6", "paper-8"])
def test_a_replay_reproduces_what_made_the_episode_succeed(task: str, tmp_path: Path) -> None:
    """paper-6 reaches the window, comes back and goes to the chair: the replay must pass the
    window too. paper-8 is literal motions: the replay must make them, not walk places."""
    options = dict(task=task, memory=tmp_path / "memory.sqlite", reports=False, **FAST)
    first = run_episode(None, RunOptions(out=tmp_path / "first", **options))
    assert first.success and not first.reused_experience
    second = run_episode(None, RunOptions(out=tmp_path / "second", **options))
    assert second.reused_experience and second.decision_calls == 0
    assert second.success, second  # judged by the same summarise() as the first run
    assert second.reached == first.reached and all(second.reached)
    if task == "paper-8":
        actions = [[m.action for s in read_episode(tmp_path / run).steps for m in s.motion]
                   for run in ("first", "second")]
        assert actions[0] == actions[1]


def test_an_episode_following_a_person_is_not_stored(tmp_path: Path) -> None:
    memory = tmp_path / "memory.sqlite"
    first = run_episode(None, RunOptions(task="paper-10", memory=memory,
                                         out=tmp_path / "first", reports=False, **FAST))
    assert first.success
    assert ExperienceStore(memory).all() == []
    assert any(e.kind == "memory" and e.message.startswith("not stored")
               for e in read_episode(tmp_path / "first").events)


def test_a_blocked_stored_path_falls_back_to_reasoning(tmp_path: Path) -> None:
    memory = tmp_path / "memory.sqlite"
    robot = SimRobot("lab")
    options = RunOptions(memory=memory, out=tmp_path / "run", reports=False, **FAST)
    # stored under the key of the agent and configuration that will look it up
    store = ExperienceStore(memory, key=Composer(resolve(options.sections())).experience_key())
    # a "memory" that walks south into the lab's wall
    store.store("Find a blue trash can.", robot.environment_signature(), robot.ground_truth(),
                0.5, [(0, 0), (0, -1), (0, -2), (0, -3)], 180.0)
    robot.close()
    summary = run_episode("Find a blue trash can.", options)
    assert not summary.reused_experience and summary.decision_calls > 0 and summary.success
    events = read_episode(tmp_path / "run").events
    assert any("reasoning instead" in e.message for e in events)


class _FailingRobot(SimRobot):
    def __init__(self, fail_at: int, error: BaseException) -> None:
        super().__init__("lab")
        self.fail_at, self.error, self.captures = fail_at, error, 0

    def capture(self) -> Observation:
        self.captures += 1
        if self.captures == self.fail_at:
            raise self.error
        return super().capture()


@pytest.mark.parametrize(("error", "reason"), [
    (KeyboardInterrupt(), "interrupted"),
    (RobotConnectionError("the robot stopped answering"), "error: the robot stopped answering"),
])
def test_interruptions_and_errors_stop_the_robot_and_keep_the_log(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, error: BaseException,
        reason: str) -> None:
    robot = _FailingRobot(3, error)
    monkeypatch.setattr("brainnav.run.runner.make_robot", lambda options, scene: robot)
    with pytest.raises(type(error)):
        run_episode("Find a blue trash can.", RunOptions(out=tmp_path, experience=False,
                                                         **FAST))
    assert robot.stops >= 1
    episode = read_episode(tmp_path)
    assert [s.step for s in episode.steps] == [0, 1]
    assert episode.summary is not None and episode.summary.reason == reason
    assert any(e.reason == reason for e in episode.events)
    assert (tmp_path / "report.html").exists()  # the report is written even so


def test_a_killed_run_keeps_its_log(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    process = subprocess.Popen(
        [sys.executable, "-m", "brainnav", "run", "--task", "paper-5", "--out", str(out),
         "--no-experience", "--width", "64", "--height", "48"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            log = out / "episode.jsonl"
            if log.exists() and log.read_text().count('"type":"step"') >= 3:
                break
            time.sleep(0.05)
        os.kill(process.pid, signal.SIGKILL)
    finally:
        process.wait(timeout=30)
    episode = read_episode(out)  # a torn last line is left out, not a traceback
    assert episode.summary is None and len(episode.steps) >= 3
    for step in episode.steps:
        for image in step.images.values():
            assert (out / image).stat().st_size > 0


Cli = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str]) -> Cli:
    """``cli(*args)``: ``brainnav ARGS`` in this process (quick_runs.in_process): what these
    tests check, the exit code and the output, is the same as a process of its own gives."""
    return lambda *args: in_process(list(args), capsys)


@pytest.mark.parametrize(("args", "message"), [
    (["run", ""], "the instruction is empty"),
    (["run", "   "], "the instruction is empty"),
    (["run", "Find a blue trash can", "--scene", "moonbase"], "unknown scene 'moonbase'"),
    (["run", "--task", "paper-99"], "unknown task 'paper-99'"),
    (["run", "Go to the moon"], "moon"),
    (["run", "Find a chair", "--max-steps", "0"], "--max-steps"),
])
def test_bad_input_exits_2_with_a_clear_message(cli: Cli, tmp_path: Path, args: list[str],
                                                 message: str) -> None:
    done = cli(*args, "--out", str(tmp_path / "run"), "--no-experience")
    assert done.returncode == 2, done.stderr
    assert message in done.stderr
    assert not (tmp_path / "run").exists()  # refused before anything was opened


def test_run_json_summary_and_text_matching_a_task(cli: Cli, tmp_path: Path) -> None:
    done = cli("run", "walk to the cabinet on the left front side", "--json", "--out",
               str(tmp_path / "run"), "--no-experience", "--width", "64", "--height", "48")
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    for key in ("success", "navigation_error", "steps", "path_length", "reused_experience",
                "decision_calls", "run_dir"):
        assert key in summary
    assert summary["success"] is True  # the text matched paper-3, so its goal is known
    assert (tmp_path / "run" / "report.html").exists()
    assert (tmp_path / "run" / "map.png").exists()


def test_tasks_and_memory_commands(cli: Cli, tmp_path: Path) -> None:
    listed = cli("tasks")
    assert listed.returncode == 0 and len(listed.stdout.splitlines()) == len(BUILTIN_TASKS)
    memory = str(tmp_path / "m.sqlite")
    ExperienceStore(memory).store("x", "env", None, 0.5, [(0, 0), (0, 1)], 0.0)
    shown = cli("memory", "list", "--memory", memory)
    assert "1 stored experiences" in shown.stdout and " x" in shown.stdout
    cleared = cli("memory", "clear", "--memory", memory)
    assert "removed 1" in cleared.stdout
    assert "0 stored" in cli("memory", "list", "--memory", memory).stdout


@pytest.mark.parametrize(("task", "paraphrase"), [
    ("paper-1", "Please locate the blue bin"),
    ("paper-3", "Head to the cupboard at the front left"),
    ("paper-4", "Go and stand between the chair and the box"),
    ("paper-6", "Go to the window side first and then to a seat"),
])
def test_paraphrases_reach_the_same_goal(task: str, paraphrase: str, tmp_path: Path) -> None:
    from brainnav.scene.layout import resolve
    from brainnav.scene.loader import load_scene
    from brainnav.tasks.goals import judge
    from brainnav.tasks.task import builtin_task, resolve_goals

    paper = builtin_task(task)
    summary = run_episode(paraphrase, RunOptions(scene=paper.scene, out=tmp_path,
                                                 experience=False, reports=False,
                                                 **FAST))
    assert summary.success is None  # not a built-in task's text: no goal known to the run
    steps = read_episode(tmp_path).steps
    path = [(s.true_pose.x, s.true_pose.y) for s in steps if s.true_pose]
    last = [m.true_pose for s in steps for m in s.motion if m.true_pose]
    path.append((last[-1].x, last[-1].y))
    goals = resolve_goals(paper, resolve(load_scene(paper.scene)))
    assert judge(goals, path, summary.stopped).success


# ------------------------------------------------------------------ the lean loop
def _agent(robot: SimRobot, log: EpisodeWriter, **kwargs: Any) -> Agent:
    options = RunOptions(experience=False, reports=False, **FAST)
    agent = build_agent(robot, options, log, max_steps=6)
    for key, value in kwargs.items():
        setattr(agent, key, value)
    return agent


def test_step_returns_the_record_it_wrote(tmp_path: Path) -> None:
    with SimRobot("lab", SimConfig(**FAST)) as robot, EpisodeWriter(tmp_path) as log:
        agent = _agent(robot, log)
        with pytest.raises(RuntimeError, match="begin"):
            agent.step()
        agent.begin("Find a blue trash can.")
        first = agent.step()
        second = agent.step()
    assert isinstance(first, StepRecord) and (first.step, second.step) == (0, 1)
    assert read_episode(tmp_path).steps == (first, second)
    assert first.decision is not None and first.images.keys() == {"front", "right", "back",
                                                                  "left"}


def test_run_with_subgoals_given_does_not_plan_again(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    subgoals = parse_instruction("Find a blue trash can.")
    calls: list[dict[str, Any]] = [{"purpose": "decision", "model": "scripted",
                                    "prompt_tokens": 10, "completion_tokens": 2}]
    with SimRobot("lab", SimConfig(**FAST)) as robot, EpisodeWriter(tmp_path) as log:
        agent = _agent(robot, log, model_calls=lambda: [calls.pop()] if calls else [])
        planned: list[str] = []
        original = agent.decision.plan
        monkeypatch.setattr(agent.decision, "plan",
                            lambda text: planned.append(text) or original(text))
        agent.begin("Find a blue trash can.", subgoals)
        assert not planned  # composition planned already: step 0 is not repeated
        while not agent.finished:
            agent.step()
        summary = agent.end()
    assert summary.subgoals == tuple(s.describe() for s in subgoals)
    assert summary.model_calls == 1 and summary.prompt_tokens == 10
    assert read_episode(tmp_path).steps[0].model_calls[0].model == "scripted"


# ------------------------------------------------------------ privileged truth
class _SpyDecision:
    """Wraps a decision center and notes whether each step's observation carried truth."""

    def __init__(self, inner: Any, requires: frozenset[Any]) -> None:
        self.inner, self.requires, self.name = inner, requires, "spy"
        self.truths: list[bool] = []

    @property
    def calls(self) -> int:
        return int(self.inner.calls)

    def plan(self, instruction: str) -> Any:
        return self.inner.plan(instruction)

    def decide(self, context: Any) -> Any:
        assert context.observation is not None and context.observation.views
        self.truths.append(context.observation.truth is not None)
        return self.inner.decide(context)


class _SpyPerceiver:
    name = "spy-perceiver"
    requires: frozenset[Any] = frozenset()

    def __init__(self, inner: Any) -> None:
        self.inner, self.truths = inner, []

    def perceive(self, observation: Observation) -> Any:
        self.truths.append(observation.truth is not None)
        return self.inner.perceive(observation)


@pytest.mark.parametrize(("requires", "sees_truth"), [
    (frozenset(), False), (frozenset({"RGB"}), False), (frozenset({"SIM_TRUTH"}), True)])
def test_only_a_part_that_requires_sim_truth_sees_it(
        tmp_path: Path, requires: frozenset[str], sees_truth: bool) -> None:
    from brainnav.interfaces import Capability

    declared = frozenset(Capability[name] for name in requires)
    with SimRobot("lab", SimConfig(**FAST)) as robot, EpisodeWriter(tmp_path) as log:
        agent = _agent(robot, log)
        spy = agent.decision = _SpyDecision(agent.decision, declared)
        agent.begin("Find a blue trash can.")
        agent.step()
        agent.step()
        assert robot.capture().truth is not None  # the simulator does fill it
    assert spy.truths == [sees_truth, sees_truth]


def test_a_perceiver_that_does_not_require_sim_truth_gets_none(tmp_path: Path) -> None:
    from brainnav.perception import BlindPerceiver

    with SimRobot("lab", SimConfig(**FAST)) as robot, EpisodeWriter(tmp_path) as log:
        agent = _agent(robot, log)
        ground_truth = agent.perceiver
        spy = agent.perceiver = _SpyPerceiver(BlindPerceiver())
        agent.begin("Find a blue trash can.")
        agent.step()
        seen: list[bool] = []
        original = ground_truth.perceive
        agent.perceiver = ground_truth
        ground_truth.perceive = lambda o: seen.append(o.truth is not None) or original(o)
        agent.step()
    assert spy.truths == [False] and seen == [True]  # the ground-truth perceiver reads it


# ------------------------------------------------------------------- no dead parts
def test_model_calls_are_accounted_by_the_run_meter_alone() -> None:
    """The agent drains one UsageMeter per run (compose.models.ModelClients.drain); the
    model-backed parts keep no draining of their own, and the old log module is gone."""
    import importlib.util

    from brainnav.baselines.mapgpt import MapGptDecisionCenter
    from brainnav.decision.llm import LlmDecisionCenter
    from brainnav.perception.vlm import VlmPerceiver

    for part in (VlmPerceiver, LlmDecisionCenter, MapGptDecisionCenter):
        assert not hasattr(part, "drain_calls"), part
    assert importlib.util.find_spec("brainnav.report.log") is None


def test_the_agent_step_benchmark_feeds_the_perceiver_what_a_simulator_would() -> None:
    import importlib.util

    from brainnav.perception import GroundTruthPerceiver
    from brainnav.types import Pose

    path = Path(__file__).parents[1] / "benchmarks" / "agent_step.py"
    spec = importlib.util.spec_from_file_location("agent_step_benchmark", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    observation = bench._observation(Pose(0, 0, 0), [1.0, 2.0, 3.0, 4.0])
    assert observation.truth is not None and all(v.rgb is not None for v in observation.views)
    perception = GroundTruthPerceiver().perceive(observation)
    assert [v.free_distance for v in perception.views] == [1.0, 2.0, 3.0, 4.0]
    assert all(v.objects for v in perception.views)
    assert bench.run(3, quiet=True)[0]  # three steps of the loop run
