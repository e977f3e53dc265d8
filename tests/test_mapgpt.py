"""The MapGPT baseline end to end (``--agent mapgpt``) against the scripted server."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

from brainnav.cli.main import main
from brainnav.episode import Episode, read_episode
from brainnav.models.demo import MAPGPT_STOP, mapgpt_script
from brainnav.models.scripted import ScriptedServer
from quick_runs import no_reports

pytestmark = pytest.mark.slow  # episodes in the simulator


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-mapgpt-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def run(tmp_path: Path, script: dict[str, Any], *extra: str) -> tuple[int, Episode, list]:
    with ScriptedServer(script) as server:
        code = main(["run", "--task", "paper-1", "--agent", "mapgpt", "--width", "64",
                     "--height", "48", "--no-experience", "--out", str(tmp_path / "run"),
                     "--base-url", server.base_url, "--model-backoff", "0.01",
                     *no_reports(tmp_path), *extra])
    return code, read_episode(tmp_path / "run"), [r["body"] for r in server.requests]


def images(body: dict[str, Any]) -> int:
    return sum(p["type"] == "image_url" for p in body["messages"][1]["content"])


def test_mapgpt_episode_end_to_end(tmp_path: Path) -> None:
    code, records, bodies = run(tmp_path, mapgpt_script(), "--mapgpt-max-images", "100")
    summary = records.summary
    assert code == 0 and summary and summary.success is True and summary.stopped is True
    assert records.header.perception == "free-space" and records.header.decision == "mapgpt"
    assert len(bodies) == summary.steps == summary.model_calls == 9
    first, fourth = bodies[0], bodies[3]
    assert first["response_format"]["json_schema"]["name"] == "MapGptReply"
    text = first["messages"][1]["content"][0]["text"]
    for part in ("Instruction: Find a blue trash can.", "History: The navigation has just begun",
                 "Trajectory: Place 0", "Map:\nPlace 0 is connected with Places",
                 "Previous Planning:\nNavigation has just started",
                 "'A. go forward to Place 1 which is corresponding to Image 1'"):
        assert part in text
    assert "stop" not in re.search(r"Action options.*", text).group(0)  # not before step 3
    later = fourth["messages"][1]["content"][0]["text"]
    assert "'A. stop'" in later and "History: step 0: go forward to Place 1" in later
    assert "Supplementary Info: Place" in later and "New Planning" not in later
    # the image of every observed place, labelled, and more every step
    counts = [images(b) for b in bodies]
    assert counts == sorted(counts) and counts[-1] > counts[0] >= 3
    labels = [p["text"] for p in first["messages"][1]["content"][1:] if p["type"] == "text"]
    assert labels[0].startswith("Image ")
    assert "heading" not in text and "(0.0, 0.5)" not in text  # no coordinates, no headings
    moves = [s.decision.action.kind.value for s in records.steps if s.decision]
    assert moves[-1] == "stop" and set(moves[:-1]) == {"move"}


def test_mapgpt_stops_past_20_images_without_a_call(tmp_path: Path) -> None:
    code, records, bodies = run(tmp_path, mapgpt_script())
    steps = records.steps
    assert code == 0 and records.summary and records.summary.stopped is True
    last = steps[-1].decision
    assert last is not None and "Exceeded the image limit" in last.thought
    assert steps[-1].model_calls == () and len(bodies) == len(steps) - 1
    assert max(images(b) for b in bodies) <= 20


def test_mapgpt_refuses_a_letter_that_is_not_an_option(tmp_path: Path) -> None:
    script = {"rules": [{"when": "Action options", "replies": [
        {"json": {"Thought": "t", "New Planning": "p", "Action": "Z"}}, MAPGPT_STOP,
        MAPGPT_STOP]}]}
    code, records, _ = run(tmp_path, script, "--max-steps", "1")
    call = records.steps[0].model_calls[0]
    assert code == 0 and "Action Z is not an option" in call.rejected[0]
    decision = records.steps[0].decision
    assert decision and decision.action.kind.value == "move"  # "A" before step 3 is a move


def test_mapgpt_reads_any_instruction_itself(tmp_path: Path) -> None:
    """MapGPT plans in its replies: its plan() parses nothing, so words the rule brain cannot
    ground still reach the model."""
    with ScriptedServer(mapgpt_script()) as server:
        code = main(["run", "Find the fire extinguisher", "--agent", "mapgpt", "--width", "64",
                     "--height", "48", "--no-experience", "--out", str(tmp_path / "run"),
                     "--base-url", server.base_url, "--max-steps", "1", *no_reports(tmp_path)])
        bodies = [r["body"] for r in server.requests]
    assert code == 0 and len(bodies) == 1
    assert "Instruction: Find the fire extinguisher" in bodies[0]["messages"][1]["content"][0][
        "text"]
    assert read_episode(tmp_path / "run").header.subgoals == ("Find the fire extinguisher",)
