"""A damaged row in the experience database is skipped with a warning naming it, listed as
damaged by ``brainnav memory list``, and mended by the next success of its instruction; a file
damaged throughout still gets its one clear message."""

from __future__ import annotations

import json
import logging
import sqlite3
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from brainnav.cli.main import main
from brainnav.errors import ExperienceMemoryError
from brainnav.grounding import Grounder
from brainnav.memory import ExperienceStore
from brainnav.memory.experience import DamagedRow, Experience
from brainnav.types import Pose
from quick_runs import no_reports

START = Pose(1.0, 2.0, 90.0)

#: column -> a value this store never writes, and words of the reason it is given
DAMAGE = {
    "cells": ("[[0, 0], [1, 0", "cells '[[0, 0], [1, 0'"),
    "legs": ("{not json", "legs '{not json'"),
    "legs-shape": ('[{"cells": []}]', "at least one cell"),
    "legs-command": ('[{"cells": [[0, 0]], "commands": ["fly"]}]', "'fly'"),
    "step_length": ("half a metre", "step_length 'half a metre'"),
}


class Words:
    """Bag of words: a paraphrase that shares most words is close."""

    name, dimension = "words", 64

    def embed(self, texts: Sequence[str]) -> npt.NDArray[np.float32]:
        out = np.zeros((len(texts), self.dimension), dtype=np.float32)
        for row, text in enumerate(texts):
            for word in text.lower().split():
                out[row, zlib.crc32(word.encode()) % self.dimension] += 1.0
            out[row, 0] += 1e-3
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def _damage(path: Path, row: int, column: str, value: str) -> None:
    db = sqlite3.connect(path)
    with db:  # by hand, as another program or an editor might
        db.execute(f"UPDATE experiences SET {column.split('-')[0]} = ? WHERE id = ?",
                   (value, row))
    db.close()


def _stored(tmp_path: Path, grounder: Grounder | None = None) -> ExperienceStore:
    store = ExperienceStore(tmp_path / "memory.sqlite", grounder=grounder)
    store.store("Find a chair", "lab", START, 0.5, [(0, 0), (1, 0)], 0.0)  # row 1
    store.store("Go to the blue trash can.", "lab", START, 0.5, [(0, 0), (0, 1)], 90.0)  # 2
    return store


def _said(caplog: pytest.LogCaptureFixture) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_row_is_skipped_with_a_warning_naming_it(
        damage: str, tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    store = _stored(tmp_path)
    value, reason = DAMAGE[damage]
    _damage(store.path, 1, damage, value)
    with caplog.at_level(logging.WARNING):
        assert store.lookup("Find a chair", "lab", START, 0.5) is None
        assert store.lookup("find a chair", "lab", START, 0.5) is None  # warned once
        good = store.lookup("Go to the blue trash can.", "lab", START, 0.5)
        assert [e.id for e in store.all()] == [2]
    assert good is not None and good.cells == ((0, 0), (0, 1))
    (said,) = _said(caplog)
    assert "experience row 1 is damaged" in said and reason in said and "skipped" in said
    listing = store.listing()
    assert isinstance(listing[0], DamagedRow) and isinstance(listing[1], Experience)
    assert listing[0].id == 1 and listing[0].instruction == "Find a chair"
    store.close()


def test_a_paraphrase_lookup_skips_a_damaged_candidate(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    store = _stored(tmp_path, Grounder(Words()))
    _damage(store.path, 1, "cells", "oops")
    with caplog.at_level(logging.WARNING):
        found = store.lookup("go over to the blue trash can", "lab", START, 0.5)
    assert found is not None and found.id == 2 and found.match == "paraphrase"
    assert any("row 1 is damaged" in s for s in _said(caplog))
    store.close()


def test_the_next_success_mends_the_damaged_row(tmp_path: Path) -> None:
    store = _stored(tmp_path)
    _damage(store.path, 1, "legs", "{not json")
    store.store("Find a chair", "lab", START, 0.5, [(0, 0), (2, 0)], 0.0)
    found = store.lookup("Find a chair", "lab", START, 0.5)
    assert found is not None and found.id == 1 and found.cells == ((0, 0), (2, 0))
    assert not any(isinstance(r, DamagedRow) for r in store.listing())
    store.close()


def test_memory_list_shows_a_damaged_row_and_why(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    store = _stored(tmp_path)
    store.close()
    _damage(store.path, 1, "cells", "not json")
    assert main(["memory", "list", "--memory", str(store.path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"1 stored experiences in {store.path} (1 damaged, skipped by runs)"
    assert out[1].startswith("   1  row 1 is damaged (cells 'not json': Expecting value")
    assert out[1].endswith("skipped: Find a chair")
    assert "Go to the blue trash can." in out[2]


def test_a_file_damaged_throughout_still_says_how_to_start_afresh(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "memory.sqlite"
    path.write_bytes(b"SQLite format 3\x00" + b"\xff" * 4000)
    assert main(["memory", "list", "--memory", str(path)]) == ExperienceMemoryError.exit_code
    (said,) = capsys.readouterr().err.splitlines()
    assert "the experience memory is damaged" in said
    assert said.endswith(f"brainnav memory clear --move-aside --memory {path}")


@pytest.mark.slow
def test_a_run_walks_anew_past_its_damaged_row_and_mends_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        caplog: pytest.LogCaptureFixture) -> None:
    memory = tmp_path / "memory.sqlite"

    def run(name: str) -> dict[str, object]:
        code = main(["run", "Find a chair", "--memory", str(memory), "--width", "64",
                     "--height", "48", "--out", str(tmp_path / name), "--json",
                     *no_reports(tmp_path)])
        assert code == 0
        summary: dict[str, object] = json.loads(capsys.readouterr().out.splitlines()[-1])
        return summary

    assert not run("first")["reused_experience"]  # stopped at a chair: stored
    _damage(memory, 1, "cells", "not json")
    with caplog.at_level(logging.WARNING):
        again = run("damaged")
    assert not again["reused_experience"] and again["steps"]
    assert any("row 1 is damaged" in s for s in _said(caplog))
    assert run("mended")["reused_experience"]  # the second success replaced the damaged row
