"""Every registered robot, perceiver and decision center against its interface contract.

The cases are read from the registries of :mod:`brainnav.compose`, so a newly registered
implementation is checked without anyone writing a test for it, and each is built the way
composition builds it (its entry's config and factory). Perceivers and decision centers need
nothing but what composition gives them (a model client against the local scripted server, and
for the oracle the simulator's world); a robot needs a rig (the simulator, a fake chassis, a
``brainnav sim serve --ros2`` process), and a registered robot with no rig here fails, it is
not skipped. The checks themselves are :mod:`brainnav.testing.contracts`; the second half of
this file feeds them deliberately broken fakes, so a check that stopped checking would show.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass, field
from typing import Any, ClassVar, cast

import numpy as np
import pytest

from brainnav.compose import DECISIONS, PERCEIVERS, ROBOTS, ModelClients, ModelConfig, world_of
from brainnav.compose.perceivers import NoiseConfig, with_noise
from brainnav.errors import PerceptionError, UsageError
from brainnav.interfaces import Capability, DecisionContext, Robot
from brainnav.models.demo import explore_script
from brainnav.models.scripted import ScriptedServer
from brainnav.perception.ground_truth import GroundTruthPerceiver
from brainnav.testing.contracts import (
    ContractViolation,
    check_decision_center,
    check_perceiver,
    check_robot,
    first_step_context,
    only,
)
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    Direction,
    MacroAction,
    MotionResult,
    Observation,
    PerceivedObject,
    Perception,
    Pose,
    SimTruth,
    Subgoal,
    View,
    ViewPerception,
    ViewTruth,
    normalize_heading,
)

#: Small images: the contract does not depend on the size, and rendering is the slow part.
WIDTH, HEIGHT = 64, 48
SMALL = {"width": WIDTH, "height": HEIGHT}
#: Short steps and quick turns for the robots that move in real time (fake chassis, ROS 2).
QUICK = {"step_length": 0.25, "linear_speed": 1.0, "max_linear": 1.0, "angular_speed": 2.5,
         "max_angular": 2.5}  # (the Limo's top speeds)
ROS_QUICK = {"step_length": 0.25, "angular_speed": 2.5, "max_angular": 3.0,
             "linear_speed": 0.8, "max_linear": 1.0}


# ------------------------------------------------------------------ shared fixtures
@pytest.fixture(scope="module")
def offline() -> Iterator[None]:
    """No model settings from this machine's environment or config files."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("OPENAI_API_KEY", "sk-dummy-contracts-key")
        patch.delenv("OPENAI_BASE_URL", raising=False)
        patch.delenv("BRAINNAV_CONFIG", raising=False)
        patch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")
        yield


@pytest.fixture(scope="module")
def model_server(offline: None) -> Iterator[ScriptedServer]:
    """The scripted OpenAI-compatible server: perception, BrainNav's and MapGPT's decisions."""
    with ScriptedServer(explore_script()) as server:
        yield server


@pytest.fixture(scope="module")
def models(model_server: ScriptedServer) -> ModelClients:
    """The model clients composition hands a factory, all pointed at the scripted server."""
    return ModelClients(ModelConfig(shared={"base_url": model_server.base_url,
                                            "backoff": 0.01, "retries": 1, "timeout": 20.0}))


@pytest.fixture(scope="module")
def sim() -> Iterator[Robot]:
    """One simulator for the module's perceivers and decision centers, never moved: depth
    and segmentation on, so its observation carries every capability there is."""
    entry = ROBOTS.get("sim")
    robot = entry.factory(entry.make_config({**SMALL, "depth": True, "segmentation": True}),
                          scene="lab", seed=0)
    with robot:
        yield robot


@pytest.fixture(scope="module")
def observation(sim: Robot) -> Observation:
    captured = sim.capture()
    assert frozenset(Capability) == sim.provides  # the checks below strip from everything
    return captured


@pytest.fixture(scope="module")
def context(sim: Robot, observation: Observation) -> DecisionContext:
    """The first step of task paper-1 in the lab, as the agent would hand it over."""
    perception = GroundTruthPerceiver(sim.step_length).perceive(observation)
    return first_step_context(observation, perception, instruction="Find a blue trash can.",
                              step_length=sim.step_length)


# ---------------------------------------------------------------------- robot rigs
@dataclass
class Rig:
    """How one robot is configured for the check, and how to see what it did."""

    values: dict[str, Any]  # the config's values
    scene: str | None = "lab"
    opened: Callable[[Robot], bool] | None = None  # whether its hardware is open
    idle: Callable[[Robot], bool] | None = None  # whether its motors are at zero
    size: tuple[int, int] = (HEIGHT, WIDTH)  # the images it should give


RigFactory = Callable[[pytest.FixtureRequest], AbstractContextManager[Rig]]


def sim_rig(**values: Any) -> RigFactory:
    @contextmanager
    def rig(request: pytest.FixtureRequest) -> Iterator[Rig]:
        yield Rig({**SMALL, **values})  # a simulator has nothing to open

    return rig


@contextmanager
def limo_rig(request: pytest.FixtureRequest) -> Iterator[Rig]:
    pytest.importorskip("serial")
    from brainnav.robots.limo import LimoRobot
    from brainnav.robots.limo_protocol import FakeChassis

    def opened(robot: Robot) -> bool:
        limo = cast(LimoRobot, robot)
        return bool(chassis.frames) or limo.driver._serial is not None

    def idle(robot: Robot) -> bool:
        deadline = time.monotonic() + 3.0  # the chassis thread reads the pty on its schedule
        while time.monotonic() < deadline:
            last = chassis.last_command
            if last is not None and (last.linear, last.angular) == (0.0, 0.0):
                return True
            time.sleep(0.02)
        return False

    with FakeChassis() as chassis:
        yield Rig({"port": chassis.port, "camera": "synthetic", **SMALL, **QUICK},
                  opened=opened, idle=idle)


@dataclass
class RosServer:
    domain: int
    process: subprocess.Popen[str]


@pytest.fixture(scope="module")
def ros_server() -> Iterator[RosServer]:
    """``brainnav sim serve --ros2`` on its own domain, limited to this machine (as in
    tests/test_ros2.py), shared by the ROS 2 robot's rigs."""
    pytest.importorskip("rclpy")
    from ros2_fakes import free_domain, stop_server

    domain = free_domain(20, 99)
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        patch.setenv("ROS_DOMAIN_ID", str(domain))
        process = subprocess.Popen(
            [sys.executable, "-m", "brainnav", "sim", "serve", "--ros2", "--scene", "lab",
             "--width", str(WIDTH), "--height", str(HEIGHT), "--camera-rate", "20"],
            env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        try:
            assert process.stdout is not None
            line = process.stdout.readline()  # "serving scene ..." once the node is up
            assert "serving scene" in line, line
            yield RosServer(domain, process)
        finally:
            stop_server(process)


def ros2_rig(sim_topics: bool) -> RigFactory:
    @contextmanager
    def rig(request: pytest.FixtureRequest) -> Iterator[Rig]:
        pytest.importorskip("rclpy")
        from brainnav.ros2.ros2_robot import Ros2Robot

        server = cast(RosServer, request.getfixturevalue("ros_server"))
        assert server.process.poll() is None, "the ROS 2 simulator server died"

        def opened(robot: Robot) -> bool:
            return cast(Ros2Robot, robot)._link is not None

        def idle(robot: Robot) -> bool:
            guard = cast(Ros2Robot, robot)._guard
            return guard is None or guard.last_command == (0.0, 0.0)

        yield Rig({"sim": sim_topics, "domain_id": server.domain, **ROS_QUICK},
                  scene=None, opened=opened, idle=idle)

    return rig


#: Every registered robot's ways of being checked; a registered name missing here fails.
ROBOT_RIGS: dict[str, dict[str, RigFactory]] = {
    "sim": {"images": sim_rig(), "depth": sim_rig(depth=True, segmentation=True)},
    "limo": {"fake-chassis": limo_rig},
    "ros2": {"sim-serve": ros2_rig(sim_topics=True), "camera-only": ros2_rig(sim_topics=False)},
}


def _robot_cases() -> list[Any]:
    cases = []
    for name in ROBOTS.names():
        labels = list(ROBOT_RIGS.get(name, {})) or ["no-rig"]  # no rig: a failing case
        cases += [pytest.param(name, label, id=f"{name}-{label}") for label in labels]
    return cases


# ------------------------------------------------------------- the registered parts
def test_every_rig_is_a_registered_robot() -> None:
    assert set(ROBOT_RIGS) <= set(ROBOTS.names()), "a rig for a robot no longer registered"


@pytest.mark.slow  # a subprocess
@pytest.mark.parametrize(("name", "rig_name"), _robot_cases())
def test_registered_robot_meets_the_robot_contract(name: str, rig_name: str,
                                                   request: pytest.FixtureRequest) -> None:
    make_rig = ROBOT_RIGS.get(name, {}).get(rig_name)
    if make_rig is None:
        pytest.fail(f"the robot {name!r} is registered, and tests/test_contracts.py has no "
                    "rig to build it: add one to ROBOT_RIGS", pytrace=False)
    entry = ROBOTS.get(name)
    with make_rig(request) as rig:
        config = entry.make_config(rig.values)
        robot = entry.factory(config, scene=rig.scene, seed=0)
        try:
            assert isinstance(robot, entry.target_class())
            # composition refuses or accepts an agent on what the registry says, unbuilt
            assert robot.provides == entry.provides(config)
            observation = check_robot(robot, opened=_bound(rig.opened, robot),
                                      idle=_bound(rig.idle, robot))
        finally:
            robot.close()
    assert observation.views[0].rgb.shape[:2] == rig.size


def _bound(probe: Callable[[Robot], bool] | None, robot: Robot) -> Callable[[], bool] | None:
    return None if probe is None else lambda: probe(robot)


@pytest.mark.parametrize("name", PERCEIVERS.names())
def test_registered_perceiver_meets_the_perceiver_contract(
        name: str, observation: Observation, models: ModelClients,
        model_server: ScriptedServer) -> None:
    entry = PERCEIVERS.get(name)
    clients, asked = len(models.clients), len(model_server.requests)
    perceiver = entry.factory(entry.make_config({}), step_length=0.5, model=models)
    assert isinstance(perceiver, entry.target_class())
    assert perceiver.requires == entry.requires()  # what composition checked, unbuilt
    check_perceiver(perceiver, observation)
    # a model-backed perceiver asked the scripted server (no real network); no other did
    assert (len(model_server.requests) > asked) is (len(models.clients) > clients)


def test_the_noise_wrapper_keeps_the_perceiver_contract(observation: Observation) -> None:
    noisy = with_noise(GroundTruthPerceiver(), NoiseConfig(level=1.0), seed=3)
    assert noisy.requires == GroundTruthPerceiver.requires
    for _ in range(3):  # different hallucinations each call
        check_perceiver(noisy, observation)


@pytest.mark.parametrize("name", DECISIONS.names())
def test_registered_decision_center_meets_the_decision_contract(
        name: str, sim: Robot, context: DecisionContext, models: ModelClients,
        model_server: ScriptedServer) -> None:
    from brainnav.tasks.task import builtin_task, resolve_goals

    entry = DECISIONS.get(name)
    world = world_of(sim)
    assert world.layout is not None
    world = world_of(sim, resolve_goals(builtin_task("paper-1"), world.layout))
    clients, asked = len(models.clients), len(model_server.requests)
    center = entry.factory(entry.make_config({}), seed=0, model=models, world=world)
    assert isinstance(center, entry.target_class())
    assert center.requires == entry.requires()
    decision = check_decision_center(center, context, instruction="Find a blue trash can.")
    assert decision.action.kind is not ActionKind.STOP, \
        f"{name} stopped at the first step of a search: {decision.thought}"
    # a model-backed center asked the scripted server (no real network); no other did
    assert (len(model_server.requests) > asked) is (len(models.clients) > clients)


# ======================================================= the checks catch breakage
def _blank(direction: Direction, heading: float, depth: bool) -> View:
    return View(direction, heading, np.zeros((8, 8, 3), np.uint8),
                np.ones((8, 8), np.float32) if depth else None)


class FakeRobot(Robot):
    """A minimal correct robot: blank images, a pose that moves exactly as commanded."""

    name = "fake"
    step_length = 0.5

    def __init__(self, provides: frozenset[Capability] = frozenset({Capability.RGB})) -> None:
        self.provides = provides
        self.pose = Pose(0.0, 0.0, 0.0)
        self.hardware_open = False
        self.moving = False

    def connect(self) -> None:
        self.hardware_open = True

    def capture(self) -> Observation:
        views = tuple(_blank(d, self.view_heading(d), Capability.DEPTH in self.provides)
                      for d in Direction)
        truth = (SimTruth(tuple(ViewTruth() for _ in views))
                 if Capability.SIM_TRUTH in self.provides else None)
        return Observation(views, self.pose, truth=truth)

    def view_heading(self, direction: Direction) -> float:
        return normalize_heading(self.pose.heading + direction.offset)

    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        step = self.step_length if distance is None else distance
        self.pose = self.pose.moved(action.translation * step, action.turn)
        self.moving = action is not MacroAction.STOP
        return MotionResult(action, self.pose, distance_moved=abs(action.translation) * step,
                            angle_turned=action.turn)

    def stop(self) -> None:
        self.moving = False

    def close(self) -> None:
        self.hardware_open = False


class OpensWhenBuilt(FakeRobot):
    def __init__(self) -> None:
        super().__init__()
        self.connect()


class PromisesTruthItLacks(FakeRobot):
    def __init__(self) -> None:
        super().__init__(frozenset({Capability.RGB, Capability.SIM_TRUTH}))

    def capture(self) -> Observation:
        observation = super().capture()
        return Observation(observation.views, observation.pose)


class GivesDepthUnannounced(FakeRobot):
    def capture(self) -> Observation:
        observation = super().capture()
        return Observation(tuple(_blank(v.direction, v.heading, True)
                                 for v in observation.views), observation.pose)


class ViewsInWrongOrder(FakeRobot):
    def capture(self) -> Observation:
        observation = super().capture()
        return Observation(observation.views[::-1], observation.pose)


class ViewsNotTurned(FakeRobot):
    def view_heading(self, direction: Direction) -> float:
        return self.pose.heading


class ReportsAnotherAction(FakeRobot):
    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        return MotionResult(MacroAction.STOP, super().execute(action, distance).pose)


class IgnoresDistance(FakeRobot):
    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        return super().execute(action)


class TurnsTheOtherWay(FakeRobot):
    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        self.pose = self.pose.moved(0.0, -2 * action.turn)
        return super().execute(action, distance)


class AlwaysBlocked(FakeRobot):
    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        return MotionResult(action, self.pose, collided=True, obstacle="wall")


class LeavesWithoutStopping(FakeRobot):
    def __exit__(self, *exc: Any) -> None:
        self.close()


class StopFailsBeforeConnect(FakeRobot):
    def stop(self) -> None:
        if not self.hardware_open:
            raise RuntimeError("not connected")
        super().stop()


def check_fake(robot: FakeRobot) -> Observation:
    return check_robot(robot, opened=lambda: robot.hardware_open, idle=lambda: not robot.moving)


@pytest.mark.parametrize("provides", [frozenset({Capability.RGB}),
                                      frozenset({Capability.RGB, Capability.DEPTH}),
                                      frozenset(Capability)], ids=["rgb", "depth", "all"])
def test_a_minimal_correct_robot_passes(provides: frozenset[Capability]) -> None:
    robot = FakeRobot(provides)
    observation = check_fake(robot)
    assert (observation.truth is not None) is (Capability.SIM_TRUTH in provides)


@pytest.mark.parametrize(("broken", "complaint"), [
    (OpensWhenBuilt, "building it opened"),
    (PromisesTruthItLacks, "provides the simulator's truth"),
    (GivesDepthUnannounced, "carries depth"),
    (ViewsInWrongOrder, "Direction order"),
    (ViewsNotTurned, "the right view looks along"),
    (ReportsAnotherAction, r"returned the result of MacroAction\.STOP"),
    (IgnoresDistance, "moved 0.500 m .* not 0.250 m"),
    (TurnsTheOtherWay, "off the"),
    (AlwaysBlocked, r"execute\(forward\) reported a collision \(wall\)"),
    (LeavesWithoutStopping, "did not call stop"),
    (StopFailsBeforeConnect, "stop\\(\\) before connect\\(\\) raised RuntimeError"),
])
def test_the_robot_check_catches_a_broken_robot(broken: type[FakeRobot],
                                                complaint: str) -> None:
    robot = broken()
    with pytest.raises(ContractViolation, match=complaint):
        check_fake(robot)


def test_the_robot_check_sees_motors_left_running() -> None:
    class Coasts(FakeRobot):
        def stop(self) -> None:
            pass  # never zeroes the motors

    robot = Coasts()
    with pytest.raises(ContractViolation, match="motors are not at zero"):
        check_fake(robot)


# ------------------------------------------------------------------- perceivers
def _seen(observation: Observation, *, bearing: float = 5.0,
          free: float = 2.0) -> Perception:
    return Perception(tuple(
        ViewPerception(v.direction, v.heading, (PerceivedObject("chair", bearing=bearing,
                                                                distance=1.0),),
                       walkable=True, free_distance=free)
        for v in observation.views))


@dataclass
class FakePerceiver:
    """Reads the simulator's truth and says so: refuses an observation without it."""

    name: str = "fake"
    requires: frozenset[Capability] = frozenset({Capability.SIM_TRUTH})
    bearing: float = 5.0
    free: float = 2.0
    reads_truth: bool = True
    guesses: bool = False  # "unknown" becomes "free, nothing there" (the bug)

    def perceive(self, observation: Observation) -> Perception:
        if self.reads_truth and observation.truth is None:
            if self.guesses:
                return _seen(observation)
            raise PerceptionError("no truth")
        if self.reads_truth:
            assert observation.truth is not None
            _ = observation.truth.views[0].free_distance  # reads it, declared or not
        return _seen(observation, bearing=self.bearing, free=self.free)


@pytest.fixture
def fake_observation() -> Observation:
    robot = FakeRobot(frozenset(Capability))
    return robot.capture()


def test_a_correct_perceiver_passes(fake_observation: Observation) -> None:
    check_perceiver(FakePerceiver(), fake_observation)
    check_perceiver(FakePerceiver(requires=frozenset(), reads_truth=False), fake_observation)


@pytest.mark.parametrize(("broken", "complaint"), [
    (FakePerceiver(guesses=True), "answered instead of raising a BrainNavError"),
    (FakePerceiver(requires=frozenset()), "reads something it does not declare"),
    (FakePerceiver(bearing=135.0), "not in front of the camera"),
    (FakePerceiver(free=math.inf), "must be finite metres"),
    (FakePerceiver(requires=cast(Any, {Capability.SIM_TRUTH})), "must be a frozenset"),
], ids=["silent-guess", "undeclared-truth", "bearing-behind", "infinite-free", "set"])
def test_the_perceiver_check_catches_a_broken_perceiver(
        broken: FakePerceiver, complaint: str, fake_observation: Observation) -> None:
    with pytest.raises(ContractViolation, match=complaint):
        check_perceiver(broken, fake_observation)


def test_a_perceiver_that_crashes_without_images_is_caught(
        fake_observation: Observation) -> None:
    class Crashes(FakePerceiver):
        def perceive(self, observation: Observation) -> Perception:
            if not observation.views[0].rgb.size:
                raise ValueError("cannot write empty image")  # what PIL says
            return _seen(observation)

    with pytest.raises(ContractViolation, match=r"raised ValueError .* not a BrainNavError"):
        check_perceiver(Crashes(requires=frozenset({Capability.RGB})), fake_observation)


def test_the_perceiver_check_needs_an_observation_with_what_is_required(
        fake_observation: Observation) -> None:
    with pytest.raises(ValueError, match="needs an observation carrying"):
        check_perceiver(FakePerceiver(), only(fake_observation, {Capability.RGB}))


# ------------------------------------------------------------- decision centers
@dataclass
class FakeCenter:
    """Moves to the candidate on the right, as the map says to reach it."""

    name: str = "fake"
    requires: ClassVar[frozenset[Capability]] = frozenset()
    calls: int = 0
    counts: bool = True
    refuses_empty: bool = True
    place: Callable[[DecisionContext], int] | None = None
    commands: tuple[MacroAction, ...] | None = None
    kind: ActionKind = ActionKind.MOVE
    path: tuple[int, ...] = ()
    seen: list[DecisionContext] = field(default_factory=list)

    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        if self.refuses_empty and not instruction.strip():
            raise UsageError("the instruction is empty")
        return (Subgoal.in_words(instruction),)

    def decide(self, context: DecisionContext) -> Decision:
        self.calls += self.counts
        self.seen.append(context)
        right = context.map.candidates[int(Direction.RIGHT)]
        place = self.place(context) if self.place else right.place
        commands = right.commands if self.commands is None else self.commands
        return Decision("fake", (), Action(self.kind, place, self.path), commands)


@pytest.fixture
def fake_context(fake_observation: Observation) -> DecisionContext:
    return first_step_context(fake_observation, _seen(fake_observation))


def test_a_correct_decision_center_passes(fake_context: DecisionContext) -> None:
    center = FakeCenter()
    check_decision_center(center, fake_context)
    observation = center.seen[0].observation
    assert observation is not None  # cut down to what it requires: nothing
    assert observation.truth is None and observation.views[0].depth is None
    assert observation.views[0].rgb.size == 0


@pytest.mark.parametrize(("broken", "complaint"), [
    (FakeCenter(place=lambda c: 999), "none of the candidate places"),
    (FakeCenter(commands=(MacroAction.FORWARD,)), "the place is to the right"),
    (FakeCenter(commands=(MacroAction.TURN_RIGHT,)), "one step forward"),
    (FakeCenter(refuses_empty=False), "an empty instruction is a UsageError"),
    (FakeCenter(counts=False), "calls went from 0 to 0"),
    (FakeCenter(kind=ActionKind.BACKTRACK, place=lambda c: c.map.current, path=(0, 42)),
     "backtrack path runs from"),
    (FakeCenter(kind=ActionKind.MACRO, commands=()), "at least one command"),
], ids=["off-map", "wrong-turn", "no-forward", "empty-instruction", "uncounted",
        "bad-backtrack", "empty-macro"])
def test_the_decision_check_catches_a_broken_center(
        broken: FakeCenter, complaint: str, fake_context: DecisionContext) -> None:
    with pytest.raises(ContractViolation, match=complaint):
        check_decision_center(broken, fake_context)
