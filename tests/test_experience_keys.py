"""Experience kept apart: the store is keyed by agent, brain and configuration; MapGPT and the
baselines never reuse nor store; an evaluation gives each agent its own store, or none."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from brainnav import RunOptions
from brainnav.cli.main import main
from brainnav.compose import Composer, resolve
from brainnav.episode import read_episode
from brainnav.eval.run import EvalSettings, experience_path, plan_jobs, run_job
from brainnav.memory import ExperienceStore
from brainnav.memory.experience import DEFAULT_KEY, LEGACY_KEY
from brainnav.tasks.task import builtin_task
from quick_runs import no_reports

DEAD_URL = "http://127.0.0.1:9/v1"  # nothing listens there
SMALL = ["--width", "64", "--height", "48"]


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-experience-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def composer(**options: object) -> Composer:
    return Composer(resolve(RunOptions(**options).sections()))  # type: ignore[arg-type]


def run(tmp_path: Path, name: str, memory: Path, *extra: str) -> tuple[int, dict]:
    code = main(["run", "--task", "paper-1", *SMALL, "--memory", str(memory), "--json",
                 "--out", str(tmp_path / name), *no_reports(tmp_path), *extra])
    summary = read_episode(tmp_path / name).summary
    return code, summary.model_dump() if summary else {}


# ------------------------------------------------------------------------------ the key
def test_the_key_follows_what_changes_the_walk() -> None:
    base = composer().experience_key()
    assert base == composer().experience_key()  # stable
    assert base == composer(seed=7).experience_key()  # repeat trials share experience
    assert base.startswith("brainnav/rule ground-truth+rule dual")
    others = [composer(without=("mapping",)), composer(map_mode="topological"),
              composer(relative_only=True), composer(brain="llm"),
              composer(hallucination=0.5), composer(extras={"robot": {"step_length": 0.25}})]
    keys = {c.experience_key() for c in others}
    assert base not in keys and len(keys) == len(others)


@pytest.mark.parametrize("options", [{"agent": "mapgpt"}, {"agent": "oracle"},
                                     {"agent": "random"}, {"decision": "random"},
                                     {"without": ("memory",)},
                                     {"experience": False}])
def test_baselines_neither_reuse_nor_store(options: dict) -> None:
    built = composer(**options)
    assert not built.reuses_experience
    assert built.experience_store() is None


def test_a_store_offers_only_its_own_key(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    mine = ExperienceStore(path, key="a")
    mine.store("go", "env", None, 0.5, [(0, 0), (0, 1)], 0.0)
    theirs = ExperienceStore(path, key="b")
    assert theirs.lookup("go", "env", None, 0.5) is None
    theirs.store("go", "env", None, 0.5, [(0, 0), (1, 0)], 90.0)  # its own row, not a takeover
    found = mine.lookup("go", "env", None, 0.5)
    assert found is not None and found.cells == ((0, 0), (0, 1)) and found.key == "a"
    assert sorted(e.key for e in mine.all()) == ["a", "b"]
    mine.close()
    theirs.close()
    with pytest.raises(ValueError):
        ExperienceStore(path, key=LEGACY_KEY)


# -------------------------------------------------------------------------- old databases
OLD_SCHEMA = """
CREATE TABLE experiences (
    id INTEGER PRIMARY KEY, instruction TEXT NOT NULL, instruction_key TEXT NOT NULL,
    environment TEXT NOT NULL, start_key TEXT NOT NULL, step_length REAL NOT NULL,
    cells TEXT NOT NULL, final_heading REAL NOT NULL, created_at TEXT NOT NULL,
    uses INTEGER NOT NULL DEFAULT 0, legs TEXT,
    UNIQUE (instruction_key, environment, start_key))
"""


def test_an_old_database_keeps_working_and_its_rows_are_not_offered(tmp_path: Path) -> None:
    path = tmp_path / "old.sqlite"
    db = sqlite3.connect(path)
    db.execute(OLD_SCHEMA)
    db.execute("INSERT INTO experiences (instruction, instruction_key, environment, start_key, "
               "step_length, cells, final_heading, created_at, uses, legs) VALUES "
               "('go', 'go', 'env', '-', 0.5, '[[0,0],[0,1]]', 0.0, 'then', 3, ?)",
               (json.dumps([{"cells": [[0, 0], [0, 1]]}]),))
    db.commit()
    db.close()
    store = ExperienceStore(path)
    [old] = store.all()
    assert old.key == LEGACY_KEY and old.uses == 3 and "not offered" in old.key_text
    assert store.lookup("go", "env", None, 0.5) is None  # who walked it is unknown
    store.store("go", "env", None, 0.5, [(0, 0), (1, 0)], 0.0)  # beside it, no conflict
    found = store.lookup("go", "env", None, 0.5)
    assert found is not None and found.key == DEFAULT_KEY and found.cells == ((0, 0), (1, 0))
    store.close()
    again = ExperienceStore(path)  # reopening migrates nothing twice
    assert len(again.all()) == 2
    again.close()


# ------------------------------------------------------------------------ the audit's case
@pytest.mark.slow  # a MuJoCo world
def test_mapgpt_does_not_replay_the_rule_agents_walk(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    memory = tmp_path / "memory.sqlite"
    code, first = run(tmp_path, "rule", memory)
    assert code == 0 and first["success"] is True and not first["reused_experience"]
    [stored] = ExperienceStore(memory).all()
    assert stored.key.startswith("brainnav/rule ")

    code, again = run(tmp_path, "rule-again", memory)  # the same agent and config reuses
    assert code == 0 and again["reused_experience"] and again["decision_calls"] == 0

    capsys.readouterr()
    code, mapgpt = run(tmp_path, "mapgpt", memory, "--agent", "mapgpt", "--base-url",
                       DEAD_URL, "--model-retries", "0", "--model-backoff", "0.01")
    out = capsys.readouterr()
    assert code != 0  # it failed on the model, it did not replay
    assert not mapgpt.get("reused_experience")
    assert "SUCCESS" not in out.out + out.err
    assert len(ExperienceStore(memory).all()) == 1  # and stored nothing


@pytest.mark.slow  # a MuJoCo world
def test_a_different_ablation_does_not_reuse(tmp_path: Path) -> None:
    memory = tmp_path / "memory.sqlite"
    assert run(tmp_path, "dual", memory)[0] == 0
    code, other = run(tmp_path, "coordinate", memory, "--map-mode", "coordinate")
    assert code == 0 and not other["reused_experience"]
    keys = {e.key for e in ExperienceStore(memory).all()}
    assert len(keys) == 2  # each configuration its own


def test_memory_list_shows_the_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    memory = tmp_path / "m.sqlite"
    ExperienceStore(memory, key="brainnav/rule x #abc").store("go", "env", None, 0.5,
                                                              [(0, 0), (0, 1)], 0.0)
    assert main(["memory", "list", "--memory", str(memory)]) == 0
    assert "key brainnav/rule x #abc" in capsys.readouterr().out


# ---------------------------------------------------------------------------- evaluation
@pytest.mark.slow  # an evaluation
def test_eval_uses_no_store_unless_the_repeat_trial_setting(tmp_path: Path) -> None:
    task = builtin_task("paper-1")
    jobs = plan_jobs([task], ["brainnav", "random"], 2, tmp_path / "plain", EvalSettings())
    assert all(job.memory is None for job in jobs)

    out = tmp_path / "repeat"
    jobs = plan_jobs([task], ["brainnav", "coordinate-only"], 2, out,
                     EvalSettings(reuse_experience=True, width=64, height=48))
    assert {job.memory for job in jobs} == {experience_path(out, "brainnav"),
                                          experience_path(out, "coordinate-only")}
    results = [run_job(job) for job in jobs]
    assert all(r["error"] is None for r in results)
    for agent in ("brainnav", "coordinate-only"):
        store = ExperienceStore(experience_path(out, agent))
        [kept] = store.all()  # one store per agent, holding only that agent's walk
        assert kept.uses == 1  # trial 1 stored it, trial 2 replayed it
        store.close()
    assert not (Path(experience_path(out, "brainnav")).parent / "random.sqlite").exists()


def test_the_repeat_trial_setting_must_match_on_a_resume() -> None:
    from brainnav.eval.integrity import differences

    before = {"seed": 0}  # a folder from before the setting resumes without it
    assert differences(before, {"seed": 0}) == []
    assert differences(before, {"seed": 0, "reuse_experience": True}) != []
