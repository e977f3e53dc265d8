"""Every bad input gets a typed error: exit 2, one line on stderr, no traceback, and nothing
left behind that would block a rerun (issue 12, items 7, 8, 9 and 11).

Each case runs the ``brainnav`` command line in this process (the ``cli`` fixture: its exit
code, stdout and stderr as a user sees them); the one about a closed stdout runs a real process,
since the descriptor is what it is about."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from brainnav.errors import ConfigError
from brainnav.memory import ExperienceStore
from brainnav.tasks.suites import check_tasks
from brainnav.tasks.task import clean_instruction
from brainnav.tasks.task_file import load_tasks
from brainnav.types import Pose
from quick_runs import no_reports

from .conftest import BRAINNAV, Cli, spawn

LAB = Path(__file__).parents[2] / "src" / "brainnav" / "scene" / "builtin" / "lab.yaml"
RUN = [*BRAINNAV, "run", "--no-experience", "--max-steps", "1", "--width", "64",
       "--height", "48"]
TASK = {"id": "bin", "scene": "lab", "category": "targeted-search",
        "instruction": "Find a blue trash can.", "goals": [{"object": "trash-can"}]}


def brainnav(command: list[str], cwd: Path, **kwargs: object) -> subprocess.CompletedProcess[str]:
    process = spawn(command, cwd=cwd, **kwargs)
    try:
        stdout, stderr = process.communicate(timeout=300)
    finally:
        process.kill()
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


def assert_refused(result: subprocess.CompletedProcess[str], *words: str) -> str:
    """Exit 2, one line starting 'brainnav: error:' that holds ``words``, no traceback."""
    stderr = result.stderr
    assert result.returncode == 2, (result.returncode, stderr[-2000:])
    assert "Traceback" not in stderr, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("brainnav: error: "), stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


def lab_starting_at(path: Path, x: float, y: float) -> Path:
    text = LAB.read_text(encoding="utf-8").replace("start: {x: 0.0, y: 0.2, heading: 0}",
                                                   f"start: {{x: {x}, y: {y}, heading: 0}}")
    assert f"x: {x}, y: {y}" in text
    path.write_text(text, encoding="utf-8")
    return path


def damaged_memory(path: Path) -> Path:
    """An experience database overwritten with junk in its middle pages."""
    store = ExperienceStore(path)
    for index in range(200):
        store.store(f"find chair {index} {'x' * 200}", "lab", Pose(0, 0, 0), 0.5,
                    [(0, 0), (0, index)], 0.0)
    store.close()
    size = path.stat().st_size
    with path.open("r+b") as database:
        database.seek(size // 2)
        database.write(b"\xde\xad" * 2000)
    return path


def not_utf8(path: Path, text: str) -> Path:
    path.write_bytes(text.encode() + b"\xff\xfe\n")
    return path


# ------------------------------------------------------------------ argument values (7)
#: (case, command given the test folder, words the one error line holds)
Case = tuple[str, Callable[[Path], list[str]], tuple[str, ...]]
CASES: list[Case] = [
    ("random scene with a negative seed",
     lambda d: [*RUN, "--scene", "random:-1", "--out", str(d / "out"), "Find a chair"],
     ("random:-1", "0 or more")),
    ("negative seed",
     lambda d: [*RUN, "--seed", "-5", "--out", str(d / "out"), "Find a chair"],
     ("--seed", "0 or more", "-5")),
    ("zero image width",
     lambda d: [*BRAINNAV, "run", "--no-experience", "--width", "0", "--out", str(d / "out"),
                "Find a chair"],
     ("--width", "from 16 to 4096", "not 0")),
    ("render with zero image width",
     lambda d: [*BRAINNAV, "render", "lab", "--width", "0", "--out", str(d / "out")],
     ("width", "not 0")),
    ("hallucination above 1",
     lambda d: [*RUN, "--hallucination", "7", "--out", str(d / "out"), "Find a chair"],
     ("--hallucination", "from 0 (none) to 1", "not 7")),
    ("hallucination nan",
     lambda d: [*RUN, "--hallucination", "nan", "--out", str(d / "out"), "Find a chair"],
     ("--hallucination", "not nan")),
    ("invalid ROS 2 topic name",
     lambda d: [*BRAINNAV, "run", "--no-experience", "--robot", "ros2", "--perception",
                "blind", "--cmd-vel-topic", "bad topic!", "--out", str(d / "out"),
                "Find a chair"],
     ("--cmd-vel-topic", "'bad topic!' is not a ROS 2 topic name")),
    # ------------------------------------------------------------------ output folders
    ("run --out an existing file",
     lambda d: [*RUN, "--out", str(d / "a-file"), "Find a chair"],
     ("--out", "is a file, not a folder")),
    ("run --out under a file",
     lambda d: [*RUN, "--out", str(d / "a-file" / "run"), "Find a chair"],
     ("--out", "Not a directory")),
    ("render --out an existing file",
     lambda d: [*BRAINNAV, "render", "lab", "--out", str(d / "a-file")],
     ("--out", "is a file, not a folder")),
    ("render --out under a file",
     lambda d: [*BRAINNAV, "render", "lab", "--out", str(d / "a-file" / "views")],
     ("--out", "Not a directory")),
    ("--record an existing file",
     lambda d: [*RUN, "--brain", "llm", "--base-url", "http://127.0.0.1:9/v1", "--record",
                str(d / "a-file"), "--out", str(d / "out"), "Find a chair"],
     ("--record", "is a file, not a folder")),
    # ------------------------------------------------------------------ files not UTF-8
    ("scene file not UTF-8",
     lambda d: [*RUN, "--scene", str(not_utf8(d / "scene.yaml", "name: x")), "--out",
                str(d / "out"), "Find a chair"],
     ("scene.yaml", "UTF-8")),
    ("run config not UTF-8",
     lambda d: [*RUN, "--config", str(not_utf8(d / "run.toml", '[run]\nscene = "lab"')),
                "--out", str(d / "out"), "Find a chair"],
     ("run.toml", "UTF-8")),
    ("task file not UTF-8",
     lambda d: [*BRAINNAV, "eval", "--suite", str(not_utf8(d / "tasks.jsonl", "")), "--out",
                str(d / "out")],
     ("tasks.jsonl", "UTF-8")),
    # ------------------------------------------------------------------ damaged files
    ("truncated --replay recording",
     lambda d: [*RUN, "--brain", "llm", "--replay", str(d / "recording"), "--out",
                str(d / "out"), "Find a chair"],
     ("calls.jsonl:2", "not a recorded call")),
    ("damaged experience memory (run)",
     lambda d: [*BRAINNAV, "run", "--memory", str(damaged_memory(d / "memory.sqlite")),
                "--out", str(d / "out"), "Find a chair"],
     ("memory.sqlite", "is damaged", "memory clear --move-aside")),
    ("damaged experience memory (list)",
     lambda d: [*BRAINNAV, "memory", "list", "--memory",
                str(damaged_memory(d / "memory.sqlite"))],
     ("is damaged", "memory clear --move-aside")),
    ("--base-url that is no http address",
     lambda d: [*RUN, "--brain", "llm", "--base-url", "not a url", "--out", str(d / "out"),
                "Find a chair"],
     ("--base-url", "http:// or https:// address")),
    ("--memory a folder",
     lambda d: [*BRAINNAV, "run", "--memory", str(d), "--out", str(d / "out"), "Find a chair"],
     ("--memory", "folder")),
    # ------------------------------------------------------------------ scenes, tasks (11)
    ("start pose inside an object",
     lambda d: [*RUN, "--scene", str(lab_starting_at(d / "s.yaml", 0.0, 4.4)), "--out",
                str(d / "out"), "Find a chair"],
     ("start: (0, 4.4) is inside object 'trash-can'",)),
    ("start pose inside a wall",
     lambda d: [*RUN, "--scene", str(lab_starting_at(d / "s.yaml", 0.0, -1.0)), "--out",
                str(d / "out"), "Find a chair"],
     ("is inside a wall of room 'laboratory'",)),
    ("task start pose inside an object",
     lambda d: [*BRAINNAV, "eval", "--suite", str(tasks(d / "t.jsonl", start={"x": -3.72,
                                                                               "y": 2.8})),
                "--out", str(d / "out")],
     ("task 'bin'", "inside object 'cabinet-left'")),
    ("task goal no path reaches",
     lambda d: [*BRAINNAV, "eval", "--suite", str(tasks(d / "t.jsonl", scene=str(walled_in(d)),
                                                        goals=[{"object": "shut-in"}])),
                "--out", str(d / "out")],
     ("task 'bin'", "goals.0: no path reaches object 'shut-in'")),
    ("task id that is no folder name",
     lambda d: [*BRAINNAV, "eval", "--suite", str(tasks(d / "t.jsonl", id="..")), "--out",
                str(d / "out")],
     ("t.jsonl:1", "task '..'", "id")),
    ("empty YAML task file",
     lambda d: [*BRAINNAV, "eval", "--suite", str(empty(d / "t.yaml")), "--out",
                str(d / "out")],
     ("t.yaml: the task file holds no tasks",)),
    ("empty JSONL task file",
     lambda d: [*BRAINNAV, "eval", "--suite", str(empty(d / "t.jsonl")), "--out",
                str(d / "out")],
     ("t.jsonl: the task file holds no tasks",)),
    ("instruction of control characters only",
     lambda d: [*RUN, "--out", str(d / "out"), "\x1b[2J\x07\t"],
     ("the instruction is empty",)),
]


def walled_in(folder: Path) -> Path:
    """A scene whose box stands in a room without a door, apart from the start's room."""
    scene = {"name": "shut", "start": {"x": 0.0, "y": 0.0},
             "rooms": [{"name": "home", "x": -2.0, "y": -2.0, "width": 4.0, "depth": 4.0},
                       {"name": "vault", "x": 4.0, "y": -2.0, "width": 3.0, "depth": 3.0}],
             "objects": [{"id": "shut-in", "category": "box", "x": 5.5, "y": -0.5},
                         {"id": "near", "category": "box", "x": 1.0, "y": 1.0}]}
    path = folder / "shut.yaml"
    path.write_text(json.dumps(scene), encoding="utf-8")  # JSON is YAML
    return path


def tasks(path: Path, **change: object) -> Path:
    path.write_text(json.dumps({**TASK, **change}) + "\n", encoding="utf-8")
    return path


def empty(path: Path) -> Path:
    path.write_text("# no tasks yet\n", encoding="utf-8")
    return path


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "a-file").write_text("not a folder\n", encoding="utf-8")
    recording = tmp_path / "recording"
    recording.mkdir()
    line = {"key": "k", "request": {}, "response": {"choices": []}, "latency_s": 0.1}
    (recording / "calls.jsonl").write_text(json.dumps(line) + '\n{"key": "k2", "requ',
                                           encoding="utf-8")
    return tmp_path


#: Cases refused only once the scene's world is built (`render` opens it before its --out).
AFTER_THE_WORLD = ("render --out an existing file", "render --out under a file")


@pytest.mark.parametrize(("command", "words"), [
    pytest.param(*case[1:], id=case[0],
                 marks=[pytest.mark.slow] if case[0] in AFTER_THE_WORLD else [])
    for case in CASES])
def test_bad_input_is_one_line_and_exit_2(cli: Cli, folder: Path,
                                          command: Callable[[Path], list[str]],
                                          words: tuple[str, ...]) -> None:
    result = cli(command(folder), folder)
    assert_refused(result, *words)
    out = folder / "out"
    # item 8: nothing left behind, so a rerun with the same --out is not blocked
    assert not out.exists() or not any(out.iterdir()), sorted(out.rglob("*"))


# ------------------------------------------------------------------ nothing left behind (8)
def test_a_refused_run_in_an_existing_folder_leaves_it_as_it_was(cli: Cli,
                                                                  tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n", encoding="utf-8")
    result = cli([*BRAINNAV, "run", "--memory", str(tmp_path), "--out", str(out),
                  "Find a chair"], tmp_path)
    assert_refused(result, "folder")
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_render_of_a_bad_scene_creates_no_folder(cli: Cli, tmp_path: Path) -> None:
    result = cli([*BRAINNAV, "render", "random:-1", "--out", str(tmp_path / "views")], tmp_path)
    assert_refused(result, "random:-1")
    assert not (tmp_path / "views").exists()


# ------------------------------------------------------------------ --json and stdout (9)
def test_json_failure_prints_an_error_object(cli: Cli, tmp_path: Path) -> None:
    result = cli([*RUN, "--json", "--seed", "-5", "--out", str(tmp_path / "out"),
                  "Find a chair"], tmp_path)
    assert_refused(result, "--seed")
    reply = json.loads(result.stdout)
    assert reply["exit_code"] == 2 and "--seed" in reply["error"]
    assert reply["run_dir"] is None and reply["kind"] == "ConfigError"


@pytest.mark.slow  # a real process: its closed descriptor is the point
def test_closed_stdout_refuses_the_run(tmp_path: Path) -> None:
    command = " ".join(f"'{part}'" for part in [*RUN, "--out", str(tmp_path / "out"),
                                                 "Find a chair"])
    result = brainnav(["sh", "-c", f"exec {command} >&-"], cwd=tmp_path)
    assert_refused(result, "standard output is closed")
    assert not (tmp_path / "out").exists()


def test_memory_list_and_clear_on_a_missing_path_create_nothing(cli: Cli,
                                                                 tmp_path: Path) -> None:
    missing = tmp_path / "nowhere" / "memory.sqlite"
    for command in ("list", "clear"):
        result = cli([*BRAINNAV, "memory", command, "--memory", str(missing)], tmp_path)
        assert result.returncode == 0, result.stderr
        assert "0 stored experiences" in result.stdout
    assert not (tmp_path / "nowhere").exists()


# ------------------------------------------------------------------ the experience memory
def test_damaged_memory_is_moved_aside_and_started_afresh(cli: Cli, tmp_path: Path) -> None:
    path = damaged_memory(tmp_path / "memory.sqlite")
    assert_refused(cli([*BRAINNAV, "memory", "clear", "--memory", str(path)], tmp_path),
                   "--move-aside")
    moved = cli([*BRAINNAV, "memory", "clear", "--move-aside", "--memory", str(path)], tmp_path)
    assert moved.returncode == 0 and "moved" in moved.stdout, moved.stderr
    (aside,) = tmp_path.glob("memory.sqlite.damaged-*")
    assert aside.stat().st_size > 0 and not path.exists()
    listed = cli([*BRAINNAV, "memory", "list", "--memory", str(path)], tmp_path)
    assert listed.returncode == 0 and "0 stored experiences" in listed.stdout, listed.stderr


@pytest.mark.slow  # an episode in the simulator
def test_a_locked_memory_is_retried_then_warned_and_the_success_stands(cli: Cli,
                                                                       tmp_path: Path) -> None:
    path = tmp_path / "memory.sqlite"
    ExperienceStore(path).close()
    holder = sqlite3.connect(path, isolation_level=None)
    holder.execute("BEGIN IMMEDIATE")  # another writer holds the lock all episode long
    try:
        result = cli([*BRAINNAV, "run", "--task", "paper-1", "--memory", str(path), "--width",
                      "64", "--height", "48", "--out", str(tmp_path / "out"), "--json",
                      *no_reports(tmp_path)], tmp_path)
    finally:
        holder.rollback()
        holder.close()
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert "not stored" in result.stderr and "locked" in result.stderr
    summary = json.loads(result.stdout)
    assert summary["success"] is True
    log = (tmp_path / "out" / "episode.jsonl").read_text(encoding="utf-8")
    assert '"kind":"memory","message":"not stored:' in log


# ------------------------------------------------------------------ tasks and instructions
def test_a_task_files_relative_scene_is_read_beside_it(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "suite" / "scenes").mkdir(parents=True)
    scene = lab_starting_at(tmp_path / "suite" / "scenes" / "mine.yaml", 0.0, 0.4)
    path = tasks(tmp_path / "suite" / "tasks.jsonl", scene="scenes/mine.yaml")
    monkeypatch.chdir(tmp_path)  # not the task file's folder
    (task,) = load_tasks(path)
    assert Path(task.scene) == scene
    check_tasks([task])
    (builtin,) = load_tasks(tasks(tmp_path / "b.jsonl"))
    assert builtin.scene == "lab"


def test_empty_yaml_and_jsonl_task_files_are_the_same_error(tmp_path: Path) -> None:
    messages = set()
    for name, text in (("a.yaml", ""), ("b.jsonl", ""), ("c.yaml", "# none\n"),
                       ("d.jsonl", "\n# none\n"), ("e.yaml", "[]\n")):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        with pytest.raises(ConfigError) as caught:
            load_tasks(path)
        messages.add(str(caught.value).removeprefix(f"{path}: "))
    assert messages == {"the task file holds no tasks"}


@pytest.mark.parametrize(("raw", "clean"), [
    ("Find a \x1b[31mblue\x1b[0m trash can.", "Find a blue trash can."),
    ("Find a\tblue trash\ncan\r", "Find a blue trash can"),
    ("Find a blue\x00\x07 trash can\u202e.", "Find a blue trash can."),
    ("\x1b]0;pwned\x07Find a chair", "Find a chair"),
])
def test_control_characters_are_stripped_from_instructions(tmp_path: Path, raw: str,
                                                           clean: str) -> None:
    assert clean_instruction(raw) == clean
    (task,) = load_tasks(tasks(tmp_path / "t.jsonl", instruction=raw))
    assert task.instruction == clean


@pytest.mark.slow  # an episode in the simulator
def test_control_characters_never_reach_the_episode_log(cli: Cli, tmp_path: Path) -> None:
    result = cli([*RUN, "--out", str(tmp_path / "out"), "Find a \x1b[31mblue\x1b[0m trash can"],
                 tmp_path)
    assert result.returncode == 0, result.stderr
    header = json.loads((tmp_path / "out" / "episode.jsonl").read_text(
        encoding="utf-8").splitlines()[0])
    assert header["instruction"] == "Find a blue trash can"
    assert "\x1b" not in result.stdout


if sys.platform == "win32":  # pragma: no cover
    pytestmark = pytest.mark.skip(reason="POSIX shells and paths")
