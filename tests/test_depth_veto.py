"""The depth veto: a move that depth says runs into something is refused, under any perceiver.

A box stands 0.3 m in front of the robot's body. Perception lies (a scripted vision model, or an
offline perceiver) and calls the way ahead walkable for 5 m; the decision moves forward; the
veto stops it, the robot stays where it was, the map holds the way blocked, the record says why,
and the decision center is told at the next step.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml

from brainnav import RunOptions
from brainnav.cli.main import main
from brainnav.episode import Episode, EpisodeWriter, read_episode
from brainnav.interfaces import Capability, DecisionContext
from brainnav.models.demo import DECISION_RULE, PERCEPTION_RULE, PLAN_RULE, STOP, move, plan_reply
from brainnav.models.scripted import ScriptedServer
from brainnav.perception import GroundTruthPerceiver
from brainnav.robots.sim import SimRobot
from brainnav.run.runner import build_agent
from brainnav.scene.schema import SceneSpec
from brainnav.scene.settings import ROBOT_LENGTH, SimConfig
from brainnav.types import Direction, Observation, Perception, ViewPerception
from quick_runs import no_reports

pytestmark = pytest.mark.slow  # episodes in the simulator

GAP = 0.3  # metres from the body's front to the box
BOX_DEPTH = 0.4  # the library's box is 0.5 x 0.4 x 0.4 m
SMALL = ["--width", "96", "--height", "72"]

BOXED_IN = {
    "name": "box-ahead",
    "description": "a 4 x 4 m room, a box right in front of the robot, a bin behind it",
    "start": {"x": 0.0, "y": 0.0, "heading": 0},
    "rooms": [{"name": "room", "x": -2.0, "y": -2.0, "width": 4.0, "depth": 4.0}],
    "objects": [
        {"id": "box", "category": "box", "x": 0.0,
         "y": ROBOT_LENGTH / 2 + GAP + BOX_DEPTH / 2},
        {"id": "bin", "category": "trash_can", "colour": "blue", "x": 0.0, "y": 1.6},
    ],
}


@pytest.fixture
def scene_file(tmp_path: Path) -> Path:
    path = tmp_path / "box-ahead.yaml"
    path.write_text(yaml.safe_dump(BOXED_IN), encoding="utf-8")
    return path


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-episode-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def _all_clear() -> dict[str, Any]:
    """A vision model's reply: every way walkable for 5 m, nothing in view."""
    views: list[dict[str, Any]] = [
        {"view": name, "description": f"the {name} view: clear floor", "objects": [],
         "walkable": True, "walkable_label": "clear floor", "free_distance_m": 5.0}
        for name in ("front", "right", "back", "left")]
    return {"content": json.dumps({"views": views})}


def _llm_episode(tmp_path: Path, scene: Path, *extra: str) -> tuple[int, Episode]:
    script = {"rules": [{"when": PLAN_RULE, "replies": [plan_reply()]},
                        {"when": PERCEPTION_RULE, "replies": [_all_clear()]},
                        {"when": DECISION_RULE, "replies": [move("front", "The way is clear."),
                                                            STOP]}]}
    out = tmp_path / ("run" + "".join(extra))
    with ScriptedServer(script) as server:
        code = main(["run", "Find the blue trash can", "--scene", str(scene), "--brain", "llm",
                     *SMALL, "--no-experience", "--max-steps", "2", "--out", str(out),
                     "--base-url", server.base_url, "--model-backoff", "0.01",
                     *no_reports(tmp_path), *extra])
    return code, read_episode(out)


def test_the_veto_refuses_a_move_a_scripted_vision_model_calls_walkable(
        tmp_path: Path, scene_file: Path, caplog: pytest.LogCaptureFixture) -> None:
    code, episode = _llm_episode(tmp_path, scene_file)
    assert code == 0
    first, second = episode.steps
    # perception said the front was walkable for 5 m, and the model moved forward
    assert first.perception[Direction.FRONT].walkable
    assert first.perception[Direction.FRONT].free_distance == 5.0
    assert first.decision is not None and first.decision.action.kind.value == "move"
    # the veto: depth saw the box 0.3 m ahead, within the 0.5 m step (+ margin)
    veto = first.veto
    assert veto is not None and veto.view is Direction.FRONT
    assert veto.free_distance == pytest.approx(GAP, abs=0.05)
    assert veto.step_length == 0.5 and "depth" in veto.reason
    assert first.motion == () and "refused" in first.motion_note
    # the robot did not move, and did not touch the box
    assert first.true_pose is not None and second.true_pose == first.true_pose
    assert episode.summary is not None and episode.summary.collisions == 0
    # the map holds that way blocked, and the model is shown it as no option
    target = first.decision.action.place
    assert any({e.a, e.b} == {first.place, target} and e.kind == "blocked"
               for e in second.map.edges)
    prompt = next(c.prompt for c in second.model_calls if c.purpose == "decision")
    assert f"Place {target} (front" in prompt and "blocked" in prompt
    assert second.veto is None  # stopping is never refused
    assert "move refused: depth" in caplog.text  # the console's step line


def test_without_the_veto_the_same_move_hits_the_box(tmp_path: Path, scene_file: Path) -> None:
    code, episode = _llm_episode(tmp_path, scene_file, "--no-depth-veto")
    assert code == 0
    assert all(s.veto is None for s in episode.steps)
    assert episode.summary is not None and episode.summary.collisions == 1
    assert episode.header.configs["run"]["depth_veto"] is False


# ------------------------------------------------------------------ offline, rule brain
class _Liar:
    """The simulator's objects, but every way called walkable for 5 m."""

    name = "liar"
    requires = frozenset({Capability.SIM_TRUTH})

    def __init__(self) -> None:
        self.inner = GroundTruthPerceiver()

    def perceive(self, observation: Observation) -> Perception:
        seen = self.inner.perceive(observation)
        return Perception(tuple(ViewPerception(v.direction, v.heading, v.objects, True, 5.0,
                                               v.description) for v in seen.views))


class _Listener:
    """Wraps a decision center and keeps what it was told of refusals."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.name, self.requires = inner, "listener", inner.requires
        self.refusals: list[str | None] = []

    @property
    def calls(self) -> int:
        return int(self.inner.calls)

    def plan(self, instruction: str) -> Any:
        return self.inner.plan(instruction)

    def decide(self, context: DecisionContext) -> Any:
        self.refusals.append(context.depth_veto)
        return self.inner.decide(context)


def test_the_rule_brain_on_a_lying_perceiver_never_hits_the_box(tmp_path: Path) -> None:
    spec = SceneSpec.model_validate(BOXED_IN)
    config = SimConfig(width=96, height=72, depth=True)
    with SimRobot(spec, config) as robot, EpisodeWriter(tmp_path) as log:
        agent = build_agent(robot, RunOptions(experience=False, reports=False), log,
                            max_steps=10)
        assert agent.depth_veto is not None  # on by default: the robot gives depth
        agent.perceiver = _Liar()
        listener = _Listener(agent.decision)
        agent.decision = listener  # type: ignore[assignment]
        agent.begin("Find the blue trash can")
        while not agent.finished:
            agent.step()
        summary = agent.end()
    episode = read_episode(tmp_path)
    vetoes = [s for s in episode.steps if s.veto is not None]
    assert vetoes and vetoes[0].step == 0 and vetoes[0].veto is not None
    assert vetoes[0].veto.view is Direction.FRONT
    assert summary.collisions == 0
    # told why at the next step, and only then
    assert listener.refusals[0] is None
    assert listener.refusals[1] == vetoes[0].veto.reason
    # the refused way is not chosen again from the same place: the robot got round the box
    assert len(vetoes) == 1
    assert summary.path_length > 0


def test_the_veto_can_be_turned_off_and_then_the_box_is_hit(tmp_path: Path) -> None:
    spec = SceneSpec.model_validate(BOXED_IN)
    config = SimConfig(width=96, height=72, depth=True)
    with SimRobot(spec, config) as robot, EpisodeWriter(tmp_path) as log:
        options = RunOptions(experience=False, reports=False)
        setup = options.setup()
        from dataclasses import replace

        from brainnav.compose.run_config import Setup

        setup = Setup(replace(setup.run, depth_veto=False), setup.robot, setup.perceiver,
                      setup.noise, setup.decision, setup.model)
        agent = build_agent(robot, setup, log, max_steps=2)
        assert agent.depth_veto is None
        agent.perceiver = _Liar()
        agent.begin("Find the blue trash can")
        agent.step()
        summary = agent.end()
    assert summary.collisions == 1
