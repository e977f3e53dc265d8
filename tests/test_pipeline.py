"""Pipelined sensing on the Limo (the fake chassis on a pseudo-terminal) with the vlm
perceiver against the scripted server: each view perceived while the robot turns on, the
same perception as sequential sensing, views reused only while the robot has not moved."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from brainnav import RunOptions
from brainnav.agent.sensing import PipelinedSensing, SequentialSensing
from brainnav.episode import EpisodeWriter, read_episode
from brainnav.errors import InvalidValue
from brainnav.models import ModelClient
from brainnav.models.config import ModelSettings
from brainnav.models.demo import DECISION_RULE, PLAN_RULE, STOP, decision, plan_reply, view
from brainnav.models.scripted import ScriptedServer
from brainnav.perception.vlm import VlmPerceiver
from brainnav.robots.limo import LimoConfig, LimoRobot
from brainnav.robots.limo_protocol import FakeChassis
from brainnav.run.runner import build_agent
from brainnav.types import Direction, MacroAction, Observation, View, ViewPerception

pytest.importorskip("serial")

FAST = {"camera": "synthetic", "width": 64, "height": 48, "angular_speed": 2.5,
        "max_angular": 2.5, "linear_speed": 1.0, "max_linear": 1.0}
BIN = {"name": "blue trash can", "category": "trash can", "colour": "blue",
       "position": "slightly left", "distance_m": 3.0}
CHAIR = {"name": "red chair", "category": "chair", "colour": "red", "position": "right",
         "distance_m": 1.5}
#: what the model sees in each view: different in each, so a mix-up shows
SEEN: dict[str, list[dict[str, Any]]] = {"front": [BIN], "right": [CHAIR], "back": [],
                                         "left": [CHAIR, BIN]}
LABELS = {d.label: d for d in Direction}


def script(decisions: list[dict[str, Any]] | None = None,
           failing: str | None = None) -> dict[str, Any]:
    """Per-view perception, each view its own reply (``failing``'s: 401), then decisions."""
    rules: list[dict[str, Any]] = [{"when": PLAN_RULE, "replies": [plan_reply()]}]
    for name, objects in SEEN.items():
        reply = ({"status": 401, "json": {"error": {"message": "key revoked"}}}
                 if name == failing else {"json": view(name, objects, walkable=name != "back")})
        rules.append({"when": f"Here is the {name} view", "replies": [reply]})
    rules.append({"when": DECISION_RULE, "replies": decisions or [STOP]})
    return {"rules": rules}


@pytest.fixture
def chassis() -> Iterator[FakeChassis]:
    with FakeChassis() as fake:
        yield fake


@pytest.fixture
def server() -> Iterator[ScriptedServer]:
    with ScriptedServer(script()) as scripted:
        yield scripted


def limo(chassis: FakeChassis, sensing: str = "pipelined",
         face_front: str = "while-waiting") -> LimoRobot:
    return LimoRobot(LimoConfig(port=chassis.port, sensing=sensing,  # type: ignore[arg-type]
                                face_front=face_front, **FAST))  # type: ignore[arg-type]


def perceiver(server: ScriptedServer) -> VlmPerceiver:
    settings = ModelSettings(base_url=server.base_url, api_key="sk-dummy", per_view=True,
                             backoff=0.01, retries=0)
    return VlmPerceiver(ModelClient(settings))


def as_is(observation: Observation) -> Observation:
    return observation


def turned(chassis: FakeChassis) -> float:
    """Clockwise degrees the chassis has turned (its yaw is counter-clockwise)."""
    return -chassis.yaw


def perception_requests(server: ScriptedServer) -> int:
    return sum("Here is the" in str(r["body"]) for r in server.requests)


def test_pipelined_perceives_what_sequential_does(server: ScriptedServer) -> None:
    with FakeChassis() as chassis, limo(chassis, "sequential") as robot:
        sequential = SequentialSensing().sense(robot, perceiver(server), as_is)
        assert abs(turned(chassis) - 360.0) < 3.0  # four views, then back to the front
    with FakeChassis() as chassis, limo(chassis, face_front="on-move") as robot:
        pipelined = PipelinedSensing().sense(robot, perceiver(server), as_is)
        assert abs(turned(chassis) - 270.0) < 3.0  # it stays facing the last view
    assert pipelined.perception == sequential.perception
    assert pipelined.order == tuple(Direction) and pipelined.reused == ()
    assert pipelined.perception.view(Direction.LEFT).objects[0].category == "chair"
    assert round(pipelined.observation.pose.heading) % 360 == 0  # the step's front
    assert perception_requests(server) == 8


class GatedPerceiver:
    """Answers the front view only once the robot has turned on by 45 degrees: with the
    call in flight while the robot turns, that happens; after the capture it never would."""

    name = "gated"

    def __init__(self, chassis: FakeChassis) -> None:
        self.chassis = chassis
        self.turned_during_call: dict[Direction, bool] = {}
        self.lock = threading.Lock()

    def perceive_view(self, view: View) -> ViewPerception:
        start = turned(self.chassis)
        deadline = time.monotonic() + 15.0
        moved_on = False
        while time.monotonic() < deadline and view.direction is Direction.FRONT:
            if turned(self.chassis) - start > 45.0:
                moved_on = True
                break
            time.sleep(0.01)
        with self.lock:
            self.turned_during_call[view.direction] = moved_on
        return ViewPerception(direction=view.direction, heading=view.heading, objects=(),
                              walkable=True, free_distance=1.0, description=view.direction.label)

    def perceive(self, observation: Observation) -> Any:
        raise AssertionError("pipelined sensing asks view by view")


def test_a_view_is_perceived_while_the_robot_turns_to_the_next(chassis: FakeChassis) -> None:
    gated = GatedPerceiver(chassis)
    with limo(chassis) as robot:
        sensed = PipelinedSensing().sense(robot, gated, as_is)  # type: ignore[arg-type]
    # the front view's call was still in flight while the robot turned on to the right view
    assert gated.turned_during_call[Direction.FRONT]
    events = list(sensed.events)
    assert events[0] == ("captured", Direction.FRONT)
    assert [d for kind, d in events if kind == "captured"] == list(Direction)
    assert {d for kind, d in events if kind == "perceived"} == set(Direction)


def test_views_are_reused_only_while_the_robot_has_not_moved(
        chassis: FakeChassis, server: ScriptedServer) -> None:
    sensing, vlm = PipelinedSensing(), perceiver(server)
    with limo(chassis, face_front="on-move") as robot:
        first = sensing.sense(robot, vlm, as_is)
        asked = perception_requests(server)
        before = turned(chassis)
        robot.execute(MacroAction.TURN_LEFT)  # facing the left view already: no turn
        assert abs(turned(chassis) - before) < 3.0
        second = sensing.sense(robot, vlm, as_is)
        assert second.reused == tuple(Direction) and second.order == ()
        assert perception_requests(server) == asked  # no picture, no call
        assert abs(turned(chassis) - before) < 3.0
        # the old left view is the new front, relabelled
        front = second.perception.view(Direction.FRONT)
        assert front.objects == first.perception.view(Direction.LEFT).objects
        assert front.description.startswith("front:")
        assert second.perception.view(Direction.RIGHT).objects == \
            first.perception.view(Direction.FRONT).objects
        robot.execute(MacroAction.FORWARD)  # it moves: nothing seen is current
        third = sensing.sense(robot, vlm, as_is)
        assert third.reused == () and third.order == tuple(Direction)
        assert perception_requests(server) == asked + 4


def test_the_robot_turns_back_to_the_front_while_the_model_answers(
        chassis: FakeChassis, server: ScriptedServer) -> None:
    with limo(chassis) as robot:  # face_front = while-waiting, the default
        sensed = PipelinedSensing().sense(robot, perceiver(server), as_is)
        assert abs(turned(chassis) - 360.0) < 3.0  # three quarter turns, and one back
        before = turned(chassis)
        robot.execute(MacroAction.FORWARD)  # facing the front already: no turn before it
        assert abs(turned(chassis) - before) < 3.0
    assert sensed.order == tuple(Direction)


@pytest.fixture
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-episode-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def llm_options(server: ScriptedServer) -> RunOptions:
    return RunOptions(brain="llm", robot="limo", experience=False, reports=False,
                      extras={"model": {"base_url": server.base_url, "per_view": True,
                                        "backoff": 0.01}})


@pytest.mark.usefixtures("_offline")
def test_the_step_record_shows_view_order_and_reuse(chassis: FakeChassis,
                                                    tmp_path: Path) -> None:
    turn = decision("macro", commands=["turn_left"], thought="the bin is to my left")
    with ScriptedServer(script([turn, STOP])) as server, limo(chassis) as robot:
        writer = EpisodeWriter(tmp_path)
        agent = build_agent(robot, llm_options(server), writer, max_steps=3)
        agent.run("Find a blue trash can")
        writer.close()
    steps = read_episode(tmp_path).steps
    assert len(steps) == 2
    first, second = (s.sensing for s in steps)
    assert first is not None and second is not None
    assert first.mode == "pipelined" and first.order == tuple(Direction) and first.reused == ()
    assert second.order == () and second.reused == tuple(Direction)  # turned in place
    assert [c.purpose for c in steps[1].model_calls] == ["decision"]
    assert steps[1].perception[0].objects[0].category == "chair"  # the old left view


@pytest.mark.usefixtures("_offline")
def test_the_simulator_keeps_sequential_sensing() -> None:
    from brainnav.robots.sim import SimRobot

    assert SimRobot.sensing == "sequential"
    assert LimoConfig().sensing == "pipelined"


def test_sensing_is_a_limo_setting(chassis: FakeChassis, server: ScriptedServer) -> None:
    with limo(chassis, "sequential") as robot:
        sensed = PipelinedSensing().sense(robot, perceiver(server), as_is)
        # a sequential robot hands its views on after the whole turn, back at the front
        assert abs(turned(chassis) - 360.0) < 3.0
        assert sensed.order == tuple(Direction)
    with pytest.raises(InvalidValue, match="sequential or pipelined"):
        LimoConfig(sensing="sometimes")  # type: ignore[arg-type]


def test_a_commanded_move_makes_the_views_stale_whatever_the_odometry_says() -> None:
    from brainnav.robots.views import StepFront

    front = StepFront()
    front.take(MacroAction.TURN_LEFT)
    assert not front.translated  # a turn in place: the pictures are still the same
    front.take(MacroAction.FORWARD)
    assert front.translated  # odometry that lags under load must not make them look fresh
