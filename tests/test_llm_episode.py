"""Whole ``brainnav run --brain llm`` episodes in the lab, against the scripted server."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from brainnav.cli.main import main
from brainnav.episode import Episode, ModelCall, StepRecord, read_episode
from brainnav.models.demo import (
    PLAN_RULE,
    STOP,
    brainnav_script,
    decision,
    move,
    perception_reply,
    plan_reply,
)
from brainnav.models.scripted import ScriptedServer
from quick_runs import no_reports

pytestmark = pytest.mark.slow  # episodes in the simulator against the scripted model server

SMALL = ["--width", "64", "--height", "48"]
DEAD_URL = "http://127.0.0.1:9/v1"  # nothing listens there: a replay must not need it


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-episode-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def episode(out: Path, base_url: str, *extra: str) -> int:
    """paper-1 with the llm brain; no reports (no test here reads them)."""
    return main(["run", "--task", "paper-1", "--brain", "llm", *SMALL, "--no-experience",
                 "--out", str(out), "--base-url", base_url, "--model-backoff", "0.01",
                 *no_reports(out.parent), *extra])


def run(tmp_path: Path, script: dict[str, Any], *extra: str,
        name: str = "run") -> tuple[int, Episode, ScriptedServer]:
    with ScriptedServer(script) as server:
        code = episode(tmp_path / name, server.base_url, *extra)
    return code, read_episode(tmp_path / name), server


def with_decisions(*replies: dict[str, Any]) -> dict[str, Any]:
    return brainnav_script(list(replies))


def steps(records: Episode) -> tuple[StepRecord, ...]:
    return records.steps


def decision_calls(records: Episode) -> list[ModelCall]:
    return [c for s in steps(records) for c in s.model_calls if c.purpose == "decision"]


def _action(records: Episode, index: int) -> dict[str, Any]:
    decision = steps(records)[index].decision
    assert decision is not None
    return decision.action.model_dump(mode="json")


def test_a_full_episode_reaches_the_goal(tmp_path: Path) -> None:
    code, records, server = run(tmp_path, brainnav_script())
    summary = records.summary
    assert code == 0 and summary is not None
    assert summary.success is True and summary.stopped is True
    assert summary.steps == 9 and summary.model_calls == 19  # the plan, then 9 x 2
    assert summary.prompt_tokens == sum(c.prompt_tokens for s in steps(records)
                                        for c in s.model_calls)
    assert summary.model_cost_usd == 0  # asked for gpt-4o, but a scripted server is free
    assert [c.purpose for c in steps(records)[0].model_calls] == ["plan", "perception",
                                                                  "decision"]
    for step in steps(records)[1:]:
        assert [c.purpose for c in step.model_calls] == ["perception", "decision"]
        assert step.perception[0].objects[0].category == "trash_can"
        assert step.perception[0].objects[0].colour == "blue"
    decision = steps(records)[5].decision
    assert decision is not None
    assert [c.value for c in decision.commands] == ["turn_left", "forward"]
    assert len(server.requests) == 19
    assert records.header.subgoals == ("go to blue trash can",)
    assert decision.plan == ("[>] 0. go to blue trash can",)


def test_the_exact_request_shape(tmp_path: Path) -> None:
    _, _, server = run(tmp_path, with_decisions(STOP), "--max-steps", "1")
    planning, perception, decide = (r["body"] for r in server.requests)
    assert planning["response_format"]["json_schema"]["name"] == "PlanReply"
    plan_system, plan_user = planning["messages"]
    assert "route planner" in plan_system["content"] and "go_to" in plan_system["content"]
    assert plan_user["content"].startswith('Instruction: "Find a blue trash can."')
    system, user = perception["messages"]
    assert "visual cortex" in system["content"] and "Walkable-area labelling" in system["content"]
    labels = [p["text"] for p in user["content"] if p["type"] == "text"][1:]
    assert labels == ["Image front:", "Image right:", "Image back:", "Image left:"]
    images = [p["image_url"] for p in user["content"] if p["type"] == "image_url"]
    assert len(images) == 4
    assert all(i["url"].startswith("data:image/jpeg;base64,") and i["detail"] == "low"
               for i in images)
    assert perception["response_format"]["json_schema"]["name"] == "PerceptionReply"
    assert decide["response_format"]["json_schema"]["name"] == "DecisionReply"
    text = decide["messages"][1]["content"]
    assert isinstance(text, str)  # the decision is text only
    for part in ("Instruction: Find a blue trash can.", "[>] 0. go to blue trash can",
                 "Place 0 (0.0, 0.0): connected with 1 (0°)", "facing 0° (north)",
                 "move to Place 1 (front, heading 0° (north) at (0.0, 0.5)", "- stop",
                 "blue trash can at (-0.6, 2.9)"):
        assert part in text


def test_an_instruction_with_a_new_kind_reaches_the_model(tmp_path: Path) -> None:
    """The llm brain does not parse: the model plans "find the fire extinguisher" (the open
    world's tests go further: tests/test_open_world.py)."""
    script = brainnav_script([STOP])
    script["rules"][0] = {"when": PLAN_RULE, "replies": [plan_reply(
        "fire extinguisher", None, "Find the fire extinguisher")]}
    with ScriptedServer(script) as server:
        code = main(["run", "Find the fire extinguisher", "--brain", "llm", *SMALL,
                     "--no-experience", "--out", str(tmp_path / "run"), "--base-url",
                     server.base_url, "--max-steps", "1", *no_reports(tmp_path)])
    assert code == 0
    names = [r["body"]["response_format"]["json_schema"]["name"] for r in server.requests]
    assert names == ["PlanReply", "PerceptionReply", "DecisionReply"]
    assert 'Instruction: "Find the fire extinguisher"' in request_text(server.requests[0])
    text = server.requests[2]["body"]["messages"][1]["content"]
    assert "Instruction: Find the fire extinguisher" in text
    assert "[>] 0. go to fire extinguisher" in text
    assert read_episode(tmp_path / "run").header.subgoals == ("go to fire extinguisher",)


def request_text(request: dict[str, Any]) -> str:
    return "\n".join(str(m["content"]) for m in request["body"]["messages"])


def test_malformed_and_schema_breaking_replies_are_asked_again(tmp_path: Path) -> None:
    replies = [{"content": '{"thought": "I will move'},
               decision("fly", 1), move("front"), STOP]
    code, records, _ = run(tmp_path, with_decisions(*replies), "--max-steps", "2")
    first = decision_calls(records)[0]
    assert code == 0 and first.replies == 3
    assert "not valid JSON" in first.rejected[0]
    assert "action" in first.rejected[1]
    assert _action(records, 0)["kind"] == "move"


def test_an_unknown_place_is_refused_never_turned_into_another_action(tmp_path: Path) -> None:
    code, records, server = run(tmp_path, with_decisions(decision("move", 999), move("front"),
                                                         STOP), "--max-steps", "2")
    first = decision_calls(records)[0]
    assert code == 0 and "Place 999 is not an adjacent candidate" in first.rejected[0]
    repair = server.requests[3]["body"]["messages"][-1]["content"]
    assert "Place 999" in repair and "[1, 2, 3, 4]" in repair
    assert _action(records, 0) == {"kind": "move", "place": 1, "path": []}


def test_a_blocked_move_is_refused(tmp_path: Path) -> None:
    blocked_right = {"capture": r"Place (?P<p>\d+) \(right",
                     "content": '{"thought": "right", "action": "move", "place": ${p}}'}
    script = {"rules": [
        {"when": PLAN_RULE, "replies": [plan_reply()]},
        {"when": "visual cortex", "replies": [perception_reply(blocked=("right",))]},
        {"when": "prefrontal", "replies": [blocked_right, move("front"), STOP]}]}
    code, records, _ = run(tmp_path, script, "--max-steps", "2")
    first = decision_calls(records)[0]
    assert code == 0 and "Place 2 (right) is blocked" in first.rejected[0]
    assert _action(records, 0)["place"] == 1


def test_wrong_commands_for_a_move_are_refused(tmp_path: Path) -> None:
    replies = [decision("move", 2, ["turn_left", "forward"]), move("front"), STOP]
    _, records, _ = run(tmp_path, with_decisions(*replies), "--max-steps", "2")
    assert "the commands are ['turn_right', 'forward']" in decision_calls(records)[0].rejected[0]


def test_a_timeout_then_an_answer(tmp_path: Path) -> None:
    slow = {**move("front"), "delay": 1.0}
    code, records, _ = run(tmp_path, with_decisions(slow, move("front"), STOP),
                           "--max-steps", "2", "--model-timeout", "0.3")
    assert code == 0 and decision_calls(records)[0].requests == 2


def test_429_then_success(tmp_path: Path) -> None:
    code, records, _ = run(tmp_path, with_decisions({"status": 429}, move("front"), STOP),
                           "--max-steps", "2")
    assert code == 0 and decision_calls(records)[0].requests == 2


def test_500_forever_ends_the_episode_cleanly(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    from brainnav.robots.sim import SimRobot

    stops: list[bool] = []
    original = SimRobot.stop

    def spy(self: SimRobot) -> None:
        stops.append(True)
        original(self)

    monkeypatch.setattr(SimRobot, "stop", spy)
    code, records, server = run(tmp_path, with_decisions({"status": 500}),
                                "--model-retries", "2")
    assert code == 1 and stops  # a known runtime failure, and the robot was told to stop
    assert "did not answer after 3 tries" in capsys.readouterr().err
    summary = records.summary
    assert summary is not None and summary.reason.startswith("error:")
    assert summary.stopped is False and summary.steps == 0
    events = {e.kind: e.message for e in records.events}
    assert events["error"].startswith("ModelUnavailableError")
    assert "decision" in events["model"] and "3 requests" in events["model"]
    # the plan and the perception that answered, the decision that did not
    assert summary.model_calls == 3
    assert len(server.requests) == 5


def test_replies_that_stay_invalid_end_in_a_typed_failure(tmp_path: Path) -> None:
    code, records, _ = run(tmp_path, with_decisions(decision("move", 999)),
                           "--model-repairs", "1")
    events = {e.kind: e.message for e in records.events}
    assert code == 1 and events["error"].startswith("ModelReplyError")
    assert "2 tries" in events["error"] and records.summary and records.summary.steps == 0


def _comparable(episode: Episode) -> list[dict[str, Any]]:
    """A log without what differs between two runs of one episode: times, folders, sources."""
    records = [r.model_dump(mode="json") for r in (episode.header, *episode.entries,
                                                   episode.summary) if r is not None]

    def scrub(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: scrub(v) for k, v in value.items()
                    if k not in ("started_at", "timings", "source", "run_dir", "configs")}
        if isinstance(value, list):
            return [scrub(v) for v in value]
        return value

    return [scrub(r) for r in records]


def test_record_then_replay_without_a_server(tmp_path: Path) -> None:
    code, recorded, _ = run(tmp_path, brainnav_script(), "--record", str(tmp_path / "rec"),
                            name="first")
    assert code == 0
    replay_code = episode(tmp_path / "again", DEAD_URL, "--replay", str(tmp_path / "rec"))
    replayed = read_episode(tmp_path / "again")
    assert replay_code == 0
    assert _comparable(replayed) == _comparable(recorded)
    calls = [c for s in steps(replayed) for c in s.model_calls]
    assert {c.source for c in calls} == {"replay"}
    assert "sk-dummy-episode-key" not in (tmp_path / "rec" / "calls.jsonl").read_text()
    saved = json.loads((tmp_path / "rec" / "meta.json").read_text())
    assert saved["structured"] == "json_schema"


def test_per_view_perception_and_mixing_components(tmp_path: Path) -> None:
    _, records, server = run(tmp_path, with_decisions(STOP), "--max-steps", "1",
                             "--per-view", name="per-view")
    purposes = sorted(c.purpose for c in steps(records)[0].model_calls)
    assert purposes == ["decision", "perception:back", "perception:front", "perception:left",
                        "perception:right", "plan"]
    assert all(len([p for p in r["body"]["messages"][1]["content"]
                    if p["type"] == "image_url"]) == 1 for r in server.requests[1:5])
    _, records, server = run(tmp_path, with_decisions(STOP), "--max-steps", "1",
                             "--perception", "ground-truth", name="mixed")
    assert [c.purpose for c in steps(records)[0].model_calls] == ["plan", "decision"]
    assert records.header.perception == "ground-truth" and records.header.decision == "llm"


def test_calls_are_logged_through_the_hallucination_wrapper(tmp_path: Path) -> None:
    _, records, _ = run(tmp_path, with_decisions(STOP), "--max-steps", "1",
                        "--hallucination", "0.2")
    assert [c.purpose for c in steps(records)[0].model_calls] == ["plan", "perception",
                                                                      "decision"]
