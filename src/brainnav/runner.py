"""Compose an agent from options and run one episode: what ``brainnav run`` does.

This is where the five modules meet their configuration: the brain, the ablations, the map
mode, the robot, the task and its goals, the run folder and the reports.
"""

from __future__ import annotations

import logging
import secrets
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from brainnav.agent import Agent, EpisodeSummary, StepCallback
from brainnav.decision.base import DecisionCenter
from brainnav.decision.instruction import parse_instruction
from brainnav.episode import EpisodeWriter
from brainnav.errors import UsageError
from brainnav.goals import Goal
from brainnav.mapping import DualMap
from brainnav.memory import ExperienceStore, Memory
from brainnav.motion import MotionUnit
from brainnav.perception import Perceiver
from brainnav.registry import AGENTS, BRAINS, DECISIONS, PERCEIVERS, ROBOTS, Components, load
from brainnav.robots.base import Robot
from brainnav.tasks import Task, builtin_task, match_task, resolve_goals

log = logging.getLogger(__name__)

MODULES = ("memory", "mapping", "perception", "decision", "motion")
MapMode = Literal["dual", "coordinate", "topological"]


@dataclass(frozen=True)
class RunOptions:
    scene: str = "lab"
    task: str | None = None
    agent: str = "brainnav"  # a composition: brainnav, or a baseline (see registry.AGENTS)
    brain: str = "rule"  # shorthand for a perception + decision pair (see registry.BRAINS)
    perception: str | None = None  # overrides the brain's perceiver
    decision: str | None = None  # overrides the brain's decision centre
    robot: str = "sim"
    max_steps: int | None = None
    seed: int = 0
    memory_path: Path | None = None  # None: the user's data directory
    use_memory_store: bool = True
    out: Path | None = None
    without: frozenset[str] = field(default_factory=frozenset)
    map_mode: MapMode = "dual"
    relative_only: bool = False
    width: int = 320
    height: int = 240
    capture_mode: Literal["rig", "turn"] = "rig"
    hallucination: float = 0.0  # perception noise level, 0 = none (see perception.noise)
    reports: bool = True
    #: implementation-specific settings: robot port and camera, model record/replay folders...
    extras: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = set(self.without) - set(MODULES)
        if unknown:
            raise UsageError(f"--without takes {', '.join(MODULES)}; got {', '.join(unknown)}")
        for value, table, what in ((self.agent, AGENTS, "agent"), (self.brain, BRAINS, "brain"),
                                   (self.robot, ROBOTS, "robot")):
            if value not in table:
                raise UsageError(f"unknown {what} {value!r}; one of {', '.join(sorted(table))}")
        if self.perception is not None and self.perception not in PERCEIVERS:
            raise UsageError(f"unknown perception {self.perception!r}; one of "
                             f"{', '.join(sorted(PERCEIVERS))}")
        if self.decision is not None and self.decision not in DECISIONS:
            raise UsageError(f"unknown decision {self.decision!r}; one of "
                             f"{', '.join(sorted(DECISIONS))}")
        if self.max_steps is not None and self.max_steps < 1:
            raise UsageError("--max-steps must be at least 1")
        if self.hallucination < 0:
            raise UsageError("--hallucination must be 0 or more")

    def component_names(self) -> tuple[str, str]:
        """(perceiver, decision centre) after the agent, the brain, overrides and ablations."""
        perception, decision = BRAINS[self.brain]
        preset_perception, preset_decision = AGENTS[self.agent]
        perception = self.perception or preset_perception or perception
        decision = self.decision or preset_decision or decision
        if "perception" in self.without:
            perception = "blind"
        if "decision" in self.without:
            decision = "reactive"
        return perception, decision


def new_run_dir(base: Path = Path("runs")) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return base / f"{stamp}-{secrets.token_hex(3)}"


def resolve_task(instruction: str | None, options: RunOptions,
                 task: Task | None = None) -> tuple[str, str, Task | None]:
    """(instruction, scene, task): a task (or task id) gives all three; text + scene may match
    a built-in task."""
    if task is not None:
        return task.instruction, task.scene, task
    if options.task is not None:
        task = builtin_task(options.task)
        if instruction and instruction.strip() and instruction.strip() != task.instruction:
            raise UsageError("give either an instruction or --task, not both")
        return task.instruction, task.scene, task
    if instruction is None or not instruction.strip():
        raise UsageError("the instruction is empty; say where to go, e.g. "
                         "brainnav run \"Find a blue trash can\"")
    return instruction, options.scene, match_task(instruction, options.scene)


def make_robot(options: RunOptions, scene: str) -> Robot:
    robot: Robot = load(ROBOTS, options.robot, "robot")(Components(options, scene=scene))
    return robot


def make_decision(components: Components) -> DecisionCenter:
    _, name = components.options.component_names()
    decision: DecisionCenter = load(DECISIONS, name, "decision centre")(components)
    return decision


def make_perceiver(components: Components) -> Perceiver:
    options = components.options
    name, _ = options.component_names()
    perceiver: Perceiver = load(PERCEIVERS, name, "perceiver")(components)
    if options.hallucination > 0:
        from brainnav.perception.noise import NoisyPerceiver

        # the same seed as the robot's: the same episode hallucinates the same things
        perceiver = NoisyPerceiver(perceiver, options.hallucination, seed=options.seed)
    return perceiver


def build_agent(robot: Robot, options: RunOptions, episode_log: EpisodeWriter,
                goals: Iterable[Goal] = (), max_steps: int = 25,
                on_step: StepCallback | None = None, header: dict | None = None,
                scene: str | None = None) -> Agent:
    without = options.without
    no_mapping = "mapping" in without
    spatial_map = DualMap(robot.step_length,
                          use_coordinates=not no_mapping and options.map_mode != "topological",
                          use_topology=not no_mapping and options.map_mode != "coordinate")
    memory = Memory(enabled="memory" not in without, use_positions=spatial_map.use_coordinates)
    store = None
    if options.use_memory_store and "memory" not in without:
        store = ExperienceStore(options.memory_path)
    layout = getattr(getattr(robot, "world", robot), "layout", None)  # sim, or robot.layout
    components = Components(options, scene=scene, robot=robot, goals=tuple(goals),
                            layout=layout)
    perceiver, decision = make_perceiver(components), make_decision(components)
    return Agent(robot, perceiver, spatial_map, memory, decision,
                 MotionUnit(robot, enabled="motion" not in without,
                            relative_only=options.relative_only),
                 episode_log, experience=store, goals=tuple(goals), max_steps=max_steps,
                 header=header, forget_map=no_mapping, on_step=on_step,
                 model_calls=drain_components(perceiver, decision))


def drain_components(perceiver: object, decision: object) -> Callable[[], list[dict[str, Any]]]:
    """The model calls of the model-backed parts since the last call (until the model layer
    meters them itself); a wrapper such as the hallucination noise keeps its perceiver as
    ``inner``."""
    parts = (perceiver, getattr(perceiver, "inner", None), decision)
    drains = [d for d in (getattr(p, "drain_calls", None) for p in parts) if d is not None]

    def drain() -> list[dict[str, Any]]:
        return [call for drain_calls in drains for call in drain_calls()]

    return drain


SCENE_FILE = "scene.yaml"  # a task's modified scene, kept beside its episode log


def _scene_for_run(task: Task | None, scene: str, run_dir: Path) -> str:
    """The scene to open: the task's modified copy (start pose, events) written to the run
    folder, so the log names a scene that reproduces the episode, or the scene as named."""
    if task is None or not task.changes_scene:
        return scene
    import yaml

    from brainnav.sim.loader import load_scene
    from brainnav.tasks import scene_for_task

    spec = scene_for_task(task, load_scene(scene))
    path = run_dir / SCENE_FILE
    run_dir.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False),
                    encoding="utf-8")
    return str(path.resolve())


def run_episode(instruction: str | None, options: RunOptions,
                on_step: StepCallback | None = None, task: Task | None = None
                ) -> EpisodeSummary:
    """Run one episode; ``task`` (a :class:`Task`, e.g. from a task file) overrides
    ``options.task`` and the instruction."""
    text, scene, task = resolve_task(instruction, options, task)
    # parse before opening anything: a bad instruction is reported at once
    parse_instruction(text)
    run_dir = Path(options.out or new_run_dir())
    if (run_dir / "episode.jsonl").exists():
        raise UsageError(f"{run_dir} already holds an episode; choose another --out")
    if options.robot == "sim":
        scene = _scene_for_run(task, scene, run_dir)
    robot = make_robot(options, scene)
    with robot, EpisodeWriter(run_dir) as episode_log:
        goals: tuple[Goal, ...] = ()
        layout = getattr(getattr(robot, "world", robot), "layout", None)  # sim, or robot.layout
        if task is not None and layout is not None:
            goals = resolve_goals(task, layout)
        max_steps = options.max_steps or (task.max_steps if task else 25)
        perception, decision = options.component_names()
        header = {"scene": scene if options.robot == "sim" else None, "brain": options.brain,
                  "agent": options.agent, "perception": perception, "decision": decision,
                  "hallucination": options.hallucination,
                  "task": task.id if task else None, "category": task.category if task else None,
                  "task_scene": task.scene if task else None,
                  "seed": options.seed, "max_steps": max_steps,
                  "without": sorted(options.without), "map_mode": options.map_mode,
                  "relative_only": options.relative_only}
        agent = build_agent(robot, options, episode_log, goals, max_steps, on_step, header,
                            scene=scene)
        try:
            summary = agent.run(text)
        finally:
            if options.reports:
                _write_reports(run_dir)
    return summary


def _write_reports(run_dir: Path) -> None:
    from brainnav.episode import read_episode
    from brainnav.report.html import write_report
    from brainnav.report.maps import draw_episode_map, layout_for

    try:
        episode = read_episode(run_dir)
        draw_episode_map(episode, run_dir / "map.png", layout_for(episode))
        write_report(run_dir)
    except Exception as error:  # a report must never hide the episode's own outcome
        log.error("could not write the reports of %s: %s", run_dir, error)
