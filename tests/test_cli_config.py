"""`brainnav run` with a run config file, the configs in the episode header, and the refusal
of parts a real robot cannot serve (against the fake Limo chassis)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from brainnav.cli.main import main
from brainnav.models.demo import STOP, brainnav_script
from brainnav.models.scripted import ScriptedServer

SECRET = "sk-secret-config-test-key"
SMALL = ["--width", "64", "--height", "48"]


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", SECRET)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def header(run_dir: Path) -> dict[str, Any]:
    with (run_dir / "episode.jsonl").open(encoding="utf-8") as log:
        first: dict[str, Any] = json.loads(log.readline())
    return first


@pytest.mark.slow  # a MuJoCo world
def test_a_run_config_file_with_flags_over_it(tmp_path: Path) -> None:
    config = tmp_path / "run.toml"
    config.write_text("""
[run]
task = "paper-1"
max_steps = 3
seed = 4
experience = false
reports = false

[robot]
width = 96
height = 72

[noise]
level = 0.2
""", encoding="utf-8")
    out = tmp_path / "run"
    assert main(["run", "--config", str(config), "--height", "48", "--seed", "9", "--out",
                 str(out), "--json"]) == 0
    configs = header(out)["configs"]
    assert configs["run"]["task"] == "paper-1" and configs["run"]["max_steps"] == 3
    assert configs["run"]["seed"] == 9  # the flag won
    assert (configs["robot"]["width"], configs["robot"]["height"]) == (96, 48)
    assert configs["noise"] == {"level": 0.2, "sensor": False}  # run: exact senses
    assert configs["perceiver"]["type"] == "ground-truth" and configs["decision"]["type"] == "rule"
    assert not (out / "report.html").exists()


def test_a_bad_run_config_exits_2_naming_file_section_and_key(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = tmp_path / "run.toml"
    config.write_text("[robot]\ntype = \"sim\"\nwidht = 64\n", encoding="utf-8")
    assert main(["run", "Find a chair", "--config", str(config), "--out",
                 str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert f"{config} [robot] widht" in err and "the sim robot has no setting 'widht'" in err
    assert not (tmp_path / "run").exists()


def test_a_robot_flag_the_robot_does_not_have_exits_2(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "Find a chair", "--port", "/dev/ttyUSB0", "--out",
                 str(tmp_path / "run")]) == 2
    assert "--port: the sim robot has no setting 'port'" in capsys.readouterr().err


@pytest.mark.slow  # a server
def test_the_header_records_resolved_configs_without_the_key(tmp_path: Path) -> None:
    out = tmp_path / "first"
    with ScriptedServer(brainnav_script([STOP])) as server:
        code = main(["run", "--task", "paper-1", "--brain", "llm", *SMALL, "--no-experience",
                     "--max-steps", "2", "--out", str(out), "--base-url", server.base_url,
                     "--model-backoff", "0.01"])
    assert code == 0
    configs = header(out)["configs"]
    assert set(configs) >= {"run", "robot", "perceiver", "decision", "model"}
    assert configs["perceiver"]["type"] == "vlm" and configs["decision"]["type"] == "llm"
    for role in ("perception", "decision"):
        model = configs["model"][role]
        assert model["base_url"] == server.base_url and model["backoff"] == 0.01
        assert "api_key" not in model
    assert configs["decision"]["history"] == 8  # the llm's own config (prompt limits)
    assert SECRET not in (out / "episode.jsonl").read_text(encoding="utf-8")

    # the log repeats the run: same configs, a new folder
    again = tmp_path / "again"
    with ScriptedServer(brainnav_script([STOP])) as server:
        code = main(["run", "--config", str(out), "--out", str(again),
                     "--base-url", server.base_url])
    assert code == 0
    repeated = header(again)["configs"]
    for role in ("run", "robot", "perceiver", "noise", "decision"):
        expected = {**configs[role], "out": str(again)} if role == "run" else configs[role]
        assert repeated[role] == expected, role
    assert repeated["model"]["decision"]["base_url"] == server.base_url


# --------------------------------------------------------- a real robot, refused or not
@pytest.fixture
def chassis() -> Iterator[Any]:
    pytest.importorskip("serial")
    from brainnav.robots.limo_protocol import FakeChassis

    with FakeChassis() as fake:
        yield fake


#: the Limo's top speeds
LIMO_FAST = ["--camera", "synthetic", "--angular-speed", "2.5", "--max-angular", "2.5",
             "--linear-speed", "1", "--max-linear", "1", *SMALL]


def test_the_limo_with_the_simulators_perceiver_exits_2_before_the_motors_are_enabled(
        chassis: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    code = main(["run", "Find a chair", "--robot", "limo", "--port", chassis.port,
                 *LIMO_FAST, "--no-experience", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "the ground-truth perceiver needs simulator truth" in err
    assert "--perception vlm" in err and "depth" in err
    assert not chassis.command_mode and not chassis.frames  # nothing was ever sent
    assert not out.exists()


def test_the_limo_with_a_vision_model_proceeds(chassis: Any, tmp_path: Path,
                                               no_reports: list[str]) -> None:
    out = tmp_path / "run"
    with ScriptedServer(brainnav_script()) as server:
        code = main(["run", "Find a chair", "--robot", "limo", "--port", chassis.port,
                     *LIMO_FAST, "--perception", "vlm", "--base-url", server.base_url,
                     "--model-backoff", "0.01", "--max-steps", "1", "--no-experience",
                     "--out", str(out), "--json", *no_reports])
        requests = len(server.requests)
    assert code == 0
    assert chassis.command_mode and chassis.commands  # it drove
    assert requests >= 1  # the vision model was asked
    configs = header(out)["configs"]
    assert configs["robot"]["type"] == "limo" and configs["robot"]["port"] == chassis.port
    assert configs["perceiver"]["type"] == "vlm"
    assert configs["model"]["perception"]["base_url"] == server.base_url
