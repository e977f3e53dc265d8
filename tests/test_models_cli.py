"""``brainnav models check``, ``brainnav models serve-scripted``, ``brainnav prompts show``, and
the vlm perceiver's grounding of free words."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

from brainnav.cli.main import main
from brainnav.models.scripted import ScriptedServer
from brainnav.perception.vlm import SeenObject, _ground_object
from quick_runs import no_reports


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-cli-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


@pytest.mark.slow  # a server
def test_models_check_reports_images_and_schema(capsys: pytest.CaptureFixture[str]) -> None:
    with ScriptedServer({"replies": ['{"colour": "blue"}']}) as server:
        code = main(["models", "check", "--base-url", server.base_url, "--model", "m"])
    out = capsys.readouterr().out
    assert code == 0 and len(server.requests) == 1
    assert "images       yes (it saw: blue)" in out and "json schema  yes" in out
    assert "latency" in out and "model        m" in out


@pytest.mark.slow  # a server
def test_models_check_on_a_text_only_server(capsys: pytest.CaptureFixture[str]) -> None:
    script = {"images": False, "json_schema": False, "replies": ['{"colour": "blue"}']}
    with ScriptedServer(script) as server:
        code = main(["models", "check", "--base-url", server.base_url])
    out = capsys.readouterr().out
    assert code == 0 and "images       no" in out and "json schema  no" in out
    assert len(server.requests) == 4  # the full probe, then text, image and schema alone


@pytest.mark.slow  # a subprocess
def test_models_check_with_nothing_listening(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["models", "check", "--base-url", "http://127.0.0.1:9/v1"]) == 1
    out = capsys.readouterr().out
    assert "failed" in out and "images       unknown" in out


def test_prompts_show(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["prompts", "show"]) == 0
    out = capsys.readouterr().out
    for name in ("decision_system", "decision_user", "mapgpt_system", "perception_system"):
        assert f"==> {name}" in out
    assert main(["prompts", "show", "nope"]) == 2


@pytest.mark.slow  # a subprocess
def test_serve_scripted_from_the_command_line(tmp_path: Path) -> None:
    script = tmp_path / "script.yaml"
    script.write_text("model: demo-model\nreplies:\n  - '{\"ok\": true}'\n")
    process = subprocess.Popen([sys.executable, "-m", "brainnav", "models", "serve-scripted",
                                str(script)], stdout=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        url = line.split(" on ")[1].split()[0]
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(f"{url}/models", timeout=5) as answer:
            assert json.load(answer)["data"][0]["id"] == "demo-model"
        request = urllib.request.Request(
            f"{url}/chat/completions", data=json.dumps({"messages": [
                {"role": "user", "content": "hi"}]}).encode(), method="POST",
            headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(request, timeout=5) as answer:
            reply = json.load(answer)
        assert reply["choices"][0]["message"]["content"] == '{"ok": true}'
        assert reply["usage"]["prompt_tokens"] == 4 + 1
    finally:
        process.terminate()
        process.wait(timeout=10)


def test_demo_scripts_and_bad_scripts(tmp_path: Path) -> None:
    assert main(["models", "serve-scripted", "demo:nope"]) == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text("replies: 3\n")
    assert main(["models", "serve-scripted", str(bad)]) == 2


def test_free_words_are_grounded_in_the_vocabulary() -> None:
    obj = _ground_object(SeenObject(name="blue plastic bin", category="bin", colour="navy",
                                    position="slightly right", distance_m=2.5))
    assert (obj.category, obj.colour, obj.bearing, obj.distance) == ("trash_can", "blue", 12.0,
                                                                     2.5)
    door = _ground_object(SeenObject(name="the main door", category="door"))
    assert door.category == "door" and door.name == "main door"
    odd = _ground_object(SeenObject(name="fire extinguisher", category="fire extinguisher"))
    assert odd.category == "fire_extinguisher" and odd.label == "fire extinguisher"


# ------------------------------------------------------------- dry runs that work twice
@pytest.mark.slow  # a server
def test_models_check_passes_against_a_demo_script(capsys: pytest.CaptureFixture[str]) -> None:
    from brainnav.models.demo import resolve_script

    with ScriptedServer(resolve_script("demo:paper-1")) as server:
        code = main(["models", "check", "--base-url", server.base_url])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "answer       ok" in out and "images       yes (it saw: blue)" in out


def _episode(out: Path, base_url: str, *extra: str) -> int:
    """paper-1 with the llm brain; no reports (the tests read the summaries)."""
    return main(["run", "--task", "paper-1", "--brain", "llm", "--width", "64", "--height",
                 "48", "--no-experience", "--out", str(out), "--base-url", base_url,
                 "--model-backoff", "0.01", *no_reports(out.parent), *extra])


@pytest.mark.slow  # a server
def test_one_scripted_server_serves_episode_after_episode(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    from brainnav.episode import read_episode
    from brainnav.models.demo import resolve_script

    with ScriptedServer(resolve_script("demo:paper-1")) as server:
        codes = [_episode(tmp_path / f"run{i}", server.base_url) for i in range(3)]
    summaries = [read_episode(tmp_path / f"run{i}").summary for i in range(3)]
    assert codes == [0, 0, 0]
    assert all(s is not None and s.success for s in summaries)
    assert [s.steps for s in summaries if s] == [summaries[0].steps] * 3  # type: ignore[union-attr]
    assert server.script.restarts == 2
    out = capsys.readouterr().out
    # the default model name is gpt-4o, but the scripted server's answers cost nothing
    assert all(s is not None and s.model_cost_usd == 0.0 and s.model_calls > 0
               for s in summaries)
    assert "cost $0.0000" in out


@pytest.mark.slow  # a server
def test_the_mapgpt_demo_starts_over_each_episode(tmp_path: Path) -> None:
    from brainnav.episode import read_episode
    from brainnav.models.demo import resolve_script

    with ScriptedServer(resolve_script("demo:paper-1-mapgpt")) as server:
        # the first stops early at MapGPT's image limit, mid-route: the next still succeeds
        assert _episode(tmp_path / "cut", server.base_url, "--agent", "mapgpt") == 0
        for i in range(2):
            assert _episode(tmp_path / f"m{i}", server.base_url, "--agent", "mapgpt",
                            "--mapgpt-max-images", "100") == 0
    cut = read_episode(tmp_path / "cut").summary
    assert cut is not None and not cut.success
    ends = [read_episode(tmp_path / f"m{i}").summary for i in range(2)]
    assert all(e is not None and e.success for e in ends)
    assert server.script.restarts == 2


def test_cycle_and_restart_in_a_script() -> None:
    from brainnav.models.scripted import Script

    cycling = Script.load({"cycle": True, "replies": ["a", "b"]})
    assert [cycling.pick("x")["content"] for _ in range(5)] == ["a", "b", "a", "b", "a"]
    repeating = Script.load({"replies": ["a", "b"]})
    assert [repeating.pick("x")["content"] for _ in range(3)] == ["a", "b", "b"]
    restarting = Script.load({"restart": "^begin", "rules": [
        {"when": "step", "replies": ["one", "two", "end"]}], "replies": ["ok"]})
    picks = [restarting.pick(t)["content"]
             for t in ("begin", "step", "step", "step", "step", "begin", "step")]
    assert picks == ["ok", "one", "two", "end", "end", "ok", "one"]
    assert restarting.restarts == 1


@pytest.mark.slow  # a server
def test_a_scripted_server_is_free_unless_told_otherwise() -> None:
    from pydantic import BaseModel

    from brainnav.models import load_settings
    from brainnav.models.client import ModelClient
    from brainnav.models.images import text_part
    from brainnav.models.messages import Message

    class Colour(BaseModel):
        colour: str

    asked = [Message.user([text_part("hi")])]
    usage = {"prompt_tokens": 1000, "completion_tokens": 100}
    costs = []
    for free in (True, False):
        script = {"free": free, "replies": [{"content": '{"colour": "red"}', "usage": usage}]}
        with ScriptedServer(script) as server:
            model = ModelClient(load_settings("decision", {"base_url": server.base_url,
                                                           "model": "gpt-4o"}))
            model.complete(asked, Colour, purpose="check")
        (record,) = model.drain_calls()
        costs.append(record["cost_usd"])
    assert costs[0] == 0.0 and costs[1] == pytest.approx((1000 * 2.5 + 100 * 10.0) / 1e6)
