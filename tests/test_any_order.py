"""Go-tos said "in any order": read as one group, judged in either order, visited the
shortest way round (issue 24, item 3)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from brainnav import RunOptions
from brainnav.decision.rule_tour import bring_forward, choose, group_members
from brainnav.language import parse
from brainnav.tasks.goals import Goal, goal_orders, judge
from brainnav.types import Subgoal, SubgoalKind


@pytest.mark.parametrize("said", [
    "Visit the red chair and the white window, in any order.",
    "Go to the sofa and the door; the order does not matter.",
    "Find a chair and a trash can. The order doesn't matter.",
    "Hi! Could you check the sink and the fridge for me? I don't mind which one first.",
    "Find the table and the bookshelf, whichever is closer first.",
    "visit the plant, the sofa and the door in no particular order",
])
def test_an_any_order_phrase_groups_the_go_tos_it_is_said_of(said: str) -> None:
    read = parse(said)
    assert len(read.subgoals) >= 2
    assert {s.group for s in read.subgoals} == {1}
    assert all(s.kind is SubgoalKind.REACH for s in read.subgoals)
    assert read.describe().count("(any order)") == len(read.subgoals)
    assert not read.warnings  # the phrase is understood, not set aside


@pytest.mark.parametrize("said", [
    "Go to the chair and then the door.",
    "First walk to the red door, then go to the white window.",
    "Visit the sofa and the door.",  # a plain list keeps the order said, as tasks judge it
])
def test_without_the_phrase_the_order_is_the_one_said(said: str) -> None:
    assert {s.group for s in parse(said).subgoals} == {0}


def test_the_group_is_the_sentence_that_says_it() -> None:
    read = parse("Walk to the window. Then go to the door and the sofa in any order, "
                 "then come back here.")
    assert [s.group for s in read.subgoals] == [0, 1, 1, 0]
    assert read.subgoals[-1].kind is SubgoalKind.RETURN


def test_any_order_of_one_place_keeps_it_and_says_so() -> None:
    read = parse("Go to the door in any order.")
    assert [s.group for s in read.subgoals] == [0]
    assert any("in any order" in w for w in read.warnings)


def _reach(name: str, group: int) -> Subgoal:
    from brainnav.types import TargetSpec
    return Subgoal(SubgoalKind.REACH, name, (TargetSpec(name),), group=group)


def test_members_are_the_consecutive_subgoals_of_the_group() -> None:
    plan = (_reach("window", 0), _reach("door", 1), _reach("sofa", 1), _reach("chair", 0))
    assert group_members(plan, 1) == [1, 2]
    assert group_members(plan, 0) == [0]
    assert [s.text for s in bring_forward(plan, 1, 2)] == ["window", "sofa", "door", "chair"]
    assert bring_forward(plan, 1, 1) is plan


def test_the_tour_starts_with_the_member_that_makes_it_shortest() -> None:
    # here (0, 0); the said-first member 4 m away, the other 1 m the other way: the near one
    # first (1 + 5 m) beats the said order (4 + 5 m)
    known = {0: (4.0, 0.0), 1: (-1.0, 0.0)}

    def steps(m: int) -> float:
        return math.dist((0.0, 0.0), known[m]) / 0.5

    tour = choose(0, known, (0.0, 0.0), steps, 0.5)
    assert tour is not None and tour.member == 1 and tour.order == (1, 0)
    assert tour.steps == pytest.approx((1.0 + 5.0) / 0.5)
    assert choose(0, {}, (0.0, 0.0), steps, 0.5) is None  # none known: keep searching


def test_the_member_under_way_is_kept_when_another_order_is_hardly_shorter() -> None:
    known = {0: (2.0, 0.0), 1: (-1.9, 0.0)}  # tours of 2 + 3.9 and 1.9 + 3.9 m

    def steps(m: int) -> float:
        return math.dist((0.0, 0.0), known[m]) / 0.5

    assert choose(0, known, (0.0, 0.0), steps, 0.5).member == 0  # type: ignore[union-attr]
    assert choose(1, known, (0.0, 0.0), steps, 0.5).member == 1  # type: ignore[union-attr]


def _goal(label: str, x: float, group: int = 0) -> Goal:
    return Goal("point", label, x, 0.0, 0.5, group=group)


def test_goals_of_a_group_are_judged_in_either_order() -> None:
    path = [(0.0, 0.0), (-2.0, 0.0), (0.0, 0.0), (3.0, 0.0)]  # the second goal first
    grouped = [_goal("a", 3.0, 1), _goal("b", -2.0, 1)]
    outcome = judge(grouped, path, stopped=True)
    assert outcome.success and outcome.reached == (True, True)  # in the task's order
    ordered = [_goal("a", 3.0), _goal("b", -2.0)]
    assert not judge(ordered, path, stopped=True).success
    # each goal still has to be reached, and the stop made at the one reached last
    assert not judge(grouped, path[:2], stopped=True).success
    assert judge(grouped, path[:2], stopped=True).reached == (False, True)


def test_the_orders_are_those_of_each_group() -> None:
    goals = [_goal("a", 0), _goal("b", 1, 1), _goal("c", 2, 1), _goal("d", 3),
             _goal("e", 4, 2), _goal("f", 5, 2)]
    orders = goal_orders(goals)
    assert orders[0] == (0, 1, 2, 3, 4, 5) and len(orders) == 4
    assert all(o[0] == 0 and o[3] == 3 for o in orders)
    assert goal_orders([_goal("a", 0), _goal("b", 1)]) == [(0, 1)]


def test_a_task_file_goal_group_reaches_the_goals(tmp_path: Path) -> None:
    from brainnav.tasks.task_file import load_tasks

    path = tmp_path / "tasks.yaml"
    path.write_text("- id: two\n  scene: lab\n  category: any-order\n"
                    "  instruction: Visit the box and the door, in any order.\n"
                    "  goals:\n    - {object: box, group: 1}\n    - {object: door, group: 1}\n")
    task = load_tasks(path)[0]
    assert [g.get("group") for g in task.goals] == [1, 1]


@pytest.mark.slow  # lattice plans in a procedural building
def test_the_oracle_takes_the_order_with_the_fewest_decisions() -> None:
    from brainnav.tasks.generate import _layout
    from brainnav.tasks.lattice import Lattice, plan_best_order
    from brainnav.tasks.task import Task, resolve_goals
    from brainnav.types import Pose

    layout = _layout("random:61008")
    task = Task("t", "random:61008", "any-order", "Visit the blue chair and the grey door, "
                "in any order.", ({"object": "chair-3", "group": 1},
                                  {"object": "door-2", "group": 1}), max_steps=40)
    goals = resolve_goals(task, layout)
    start = layout.spec.start
    lattice = Lattice(layout, Pose(start.x, start.y, start.heading), 0.5)
    plan, order = plan_best_order(lattice, goals)
    said = lattice.plan(goals)
    flipped = lattice.plan(goals[::-1])
    assert plan is not None and said is not None and flipped is not None
    assert plan.decisions == min(said.decisions, flipped.decisions)
    assert order == (goals if said.decisions <= flipped.decisions else goals[::-1])


@pytest.mark.slow  # an episode in the simulator
def test_the_nearer_place_is_visited_first_and_the_visit_succeeds(tmp_path: Path) -> None:
    """random:61008: the door, said second, is seen first and nearer; the said order ran out
    of its 40 steps (lang61000-any-order-008), the shortest tour takes 15."""
    from brainnav.episode import read_episode
    from brainnav.run.runner import run_episode
    from brainnav.tasks.task import Task

    task = Task("visit", "random:61008", "any-order",
                "Visit the blue chair and the grey door, in any order.",
                ({"object": "chair-3", "group": 1}, {"object": "door-2", "group": 1}),
                max_steps=40)
    options = RunOptions(agent="brainnav", width=160, height=120, out=tmp_path / "run",
                         seed=2666489, experience=False, reports=False)
    summary = run_episode(None, options, task=task)
    assert summary.success
    episode = read_episode(tmp_path / "run")
    assert [g.group for g in episode.header.goals] == [1, 1]
    plans = [s.decision.plan for s in episode.steps if s.decision is not None]
    assert plans[-1] == ("[done] go to grey door (any order)",
                         "[done] go to blue chair (any order)")
    assert any("In any order, the shortest way is: grey door" in s.decision.thought
               for s in episode.steps if s.decision is not None)
