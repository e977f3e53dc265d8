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

from brainnav.cli import main
from brainnav.models.scripted import ScriptedServer
from brainnav.perception.vlm import SeenObject, _ground_object


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-cli-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def test_models_check_reports_images_and_schema(capsys: pytest.CaptureFixture[str]) -> None:
    with ScriptedServer({"replies": ['{"colour": "blue"}']}) as server:
        code = main(["models", "check", "--base-url", server.base_url, "--model", "m"])
    out = capsys.readouterr().out
    assert code == 0 and len(server.requests) == 1
    assert "images       yes (it saw: blue)" in out and "json schema  yes" in out
    assert "latency" in out and "model        m" in out


def test_models_check_on_a_text_only_server(capsys: pytest.CaptureFixture[str]) -> None:
    script = {"images": False, "json_schema": False, "replies": ['{"colour": "blue"}']}
    with ScriptedServer(script) as server:
        code = main(["models", "check", "--base-url", server.base_url])
    out = capsys.readouterr().out
    assert code == 0 and "images       no" in out and "json schema  no" in out
    assert len(server.requests) == 4  # the full probe, then text, image and schema alone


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
