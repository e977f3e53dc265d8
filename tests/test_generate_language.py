"""The ``language`` suite (issue 23, item 9): relation, negation and return tasks beside plain
targeted search, each finishable by the oracle, their goals the instance the words mean; the
paper's suites keep their categories and tasks."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from brainnav import RunOptions, ontology
from brainnav.language.instruction import parse_instruction
from brainnav.run.runner import run_episode
from brainnav.scene.layout import object_rooms
from brainnav.tasks import landmarks
from brainnav.tasks.generate import (
    LANGUAGE,
    NEXT_TO,
    _layout,
    _of_kind,
    _one,
    generated_suite,
    language_suite,
)
from brainnav.tasks.suites import load_suite
from brainnav.tasks.task import LANGUAGE_CATEGORIES, PAPER_CATEGORIES, Task
from brainnav.types import SubgoalKind

pytestmark = pytest.mark.slow  # procedural buildings by the dozen, and episodes

SEED = 35_000  # apart from val, test, generated:N, the protocol (30000-31199), ablation (40000-)


@pytest.fixture(scope="module")
def suite() -> list[Task]:
    return language_suite(2, SEED)


def test_the_suite_has_two_of_each_and_plain_search_as_generated(suite: list[Task]) -> None:
    assert [t.category for t in suite] == [c for c in LANGUAGE for _ in range(2)]
    assert set(LANGUAGE[1:]) == set(LANGUAGE_CATEGORIES)
    plain = [t for t in generated_suite(2, SEED) if t.category == "targeted-search"]
    ours = [t for t in suite if t.category == "targeted-search"]
    assert [(t.scene, t.instruction, t.goals) for t in ours] == [
        (t.scene, t.instruction, t.goals) for t in plain]
    assert load_suite(f"language:2@{SEED}") == suite
    # the paper's generated suites hold the paper's six categories only
    assert {t.category for t in generated_suite(2, SEED)} == set(PAPER_CATEGORIES)


def test_a_relation_task_names_the_one_with_the_landmark_or_room(suite: list[Task]) -> None:
    for task in (t for t in suite if t.category == "relation"):
        _check_relation(task)


def _relation_tasks(count: int, seed: int) -> list[Task]:
    """language:COUNT@SEED's relation tasks, built as the suite builds them (the same scenes,
    seeds and ids) without its other categories' tasks: a quarter of the time."""
    return [_one("relation", index, count, seed, f"lang{seed}") for index in range(count)]


@pytest.mark.parametrize("seed", [10_000, 47_000])
def test_every_kind_of_relation_names_its_goal_alone(seed: int, suite: list[Task]) -> None:
    """Over language:20's relation tasks every kind of relation turns up (sides, between,
    closest, farthest, next to, in a room), each naming its goal and no other instance."""
    assert _relation_tasks(2, SEED) == [t for t in suite if t.category == "relation"]
    tasks = _relation_tasks(20, seed)
    hows = {_check_relation(task) for task in tasks}
    assert {"between", "closest", "farthest", "room"} <= hows, hows
    assert hows & {"in_front_of", "behind", "left_of", "right_of"}, hows
    # walls and corners (issue 23): where a building has a thing so placed, alone of its kind;
    # between two of one kind ("the table between the two trash cans") at the val scenes
    assert hows & {"corner", "wall"}, hows
    assert "two" in hows or seed != 10_000, hows


def _check_relation(task: Task) -> str:
    """Check one relation task on the true geometry; return how it tells the goal apart."""
    layout = _layout(task.scene)
    goal = layout.object(task.goals[0]["object"])
    target = parse_instruction(task.instruction)[0].targets[0]
    assert ontology.answers_to(goal.category, target.category)
    others = _of_kind(layout, goal.category, goal.id)
    assert others  # the words must choose
    walls = [(w.corners(), w.yaw) for w in layout.walls]
    if target.place == "corner":  # right in one, no other of its kind even near one
        assert landmarks.in_a_corner(goal.footprint(), walls, strict=True)
        assert not any(landmarks.in_a_corner(o.footprint(), walls, strict=False)
                       for o in others), task.instruction
        return "corner"
    if target.place == "wall":
        assert landmarks.by_a_wall(goal.footprint(), walls, strict=True)
        assert not any(landmarks.by_a_wall(o.footprint(), walls, strict=False)
                       for o in others), task.instruction
        return "wall"
    if target.place:  # "the box in the storage room": the only one in such a room
        rooms = object_rooms(layout)
        assert target.place == f"room:{rooms[goal.id]}"
        assert all(rooms.get(o.id) != rooms[goal.id] for o in others)
        return "room"
    assert target.near is not None and target.near_how is not None, task.instruction
    marks = [m.footprint_centre() for m in _of_kind(layout, target.near, goal.id)]
    here, rest = goal.footprint_centre(), [o.footprint_centre() for o in others]
    start = (layout.spec.start.x, layout.spec.start.y)
    how = target.near_how
    if how in ("in_front_of", "behind", "left_of", "right_of"):  # as seen from the start
        assert any(landmarks.on_side(here, m, start, how, strict=True) for m in marks)
        assert not any(landmarks.on_side(o, m, start, how, strict=False)
                       for o in rest for m in marks), task.instruction
    elif how == "between":  # of two kinds, or of one ("between the two chairs")
        pairs = [(a, b.footprint_centre()) for a in marks
                 for b in _of_kind(layout, target.near_also or "", goal.id)
                 if math.dist(a, b.footprint_centre()) > 0.05]
        assert any(landmarks.between(here, a, b, strict=True) for a, b in pairs)
        assert not any(landmarks.between(o, a, b, strict=False) for o in rest
                       for a, b in pairs), task.instruction
        if target.near == target.near_also:
            return "two"
    elif how in ("closest", "farthest"):
        assert landmarks.clearly_extreme(here, rest, marks, how), task.instruction
    else:  # next to, on
        assert how in ("next_to", "on"), how
        assert any(math.dist((m.x, m.y), (goal.x, goal.y)) <= NEXT_TO
                   for m in _of_kind(layout, target.near, goal.id))
    return how


def test_a_negation_task_names_the_other_colour(suite: list[Task]) -> None:
    for task in (t for t in suite if t.category == "negation"):
        layout = _layout(task.scene)
        goal = layout.object(task.goals[0]["object"])
        (other,) = _of_kind(layout, goal.category, goal.id)
        target = parse_instruction(task.instruction)[0].targets[0]
        assert [x.colour for x in target.excluded] == [other.colour] != [goal.colour]


def test_a_return_task_is_judged_at_the_start(suite: list[Task]) -> None:
    for task in (t for t in suite if t.category == "return"):
        start = _layout(task.scene).spec.start
        assert task.goals[1] == {"point": [start.x, start.y], "label": "the start"}
        kinds = [g.kind for g in parse_instruction(task.instruction)]
        assert kinds == [SubgoalKind.REACH, SubgoalKind.RETURN]


@pytest.mark.parametrize("category", LANGUAGE_CATEGORIES)
def test_the_oracle_finishes_and_brainnav_never_stops_at_a_wrong_one(
        suite: list[Task], category: str, tmp_path: Path) -> None:
    """The oracle finishes every task; BrainNav, with exact perception, reads each and never
    stops short or at another instance (the excluded one, the one by no landmark), though a
    search may run out of steps (its SR is measured by brainnav eval, not asserted here)."""
    for i, task in enumerate(t for t in suite if t.category == category):
        for agent in ("oracle", "brainnav"):
            options = RunOptions(agent=agent, width=160, height=120,
                                 out=tmp_path / f"{agent}-{i}", seed=0, experience=False,
                                 reports=False)  # exact perception
            summary = run_episode(None, options, task=task)
            if agent == "oracle":
                assert summary.success, task.instruction
            assert summary.failure not in ("refused", "errored", "stopped-wrong"), (
                agent, task.instruction, summary.failure)
