"""The model brain's plan carries relations to landmarks, exclusions and returns (issue 23,
item 8): the schema, its checks, the subgoals they become, and whole episodes against the
scripted server (the return backtracks to the start and is judged there; a ruled-out object is
never stopped at)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from brainnav.cli.main import main
from brainnav.decision.llm import LlmDecisionCenter
from brainnav.decision.llm_goals import Home, home_option, is_excluded, seen_from_option
from brainnav.decision.llm_plan import PlanReply, check_subgoals, to_subgoals
from brainnav.episode import Episode, ModelCall, read_episode
from brainnav.memory import RememberedObject
from brainnav.models import ModelClient, ReplyRejected
from brainnav.models.config import load_settings
from brainnav.models.demo import (
    PER_VIEW_RULE,
    PERCEPTION_RULE,
    PLAN_RULE,
    STOP,
    decision,
    move,
    perception_reply,
    single_view_reply,
)
from brainnav.models.prompts import render
from brainnav.models.scripted import ScriptedServer
from brainnav.types import Pose, SubgoalKind
from quick_runs import no_reports

SMALL = ["--width", "64", "--height", "48"]

#: "go to the chair next to the window that is not red, then come back to where you started"
PLAN: dict[str, Any] = {"thought": "by the window, not the red one; back", "subgoals": [
    {"kind": "go_to", "clause": "go to the chair next to the window that is not red",
     "target": {"description": "chair", "relation": "next to the window", "near": "window",
                "excluded": [{"description": "red one", "colour": "red"}]}},
    {"kind": "return", "clause": "come back to where you started"}]}


def reply(plan: dict[str, Any]) -> PlanReply:
    return PlanReply.model_validate(plan)


# ------------------------------------------------------------------ schema and checks
def test_each_kind_reaches_the_subgoals() -> None:
    planned = reply(PLAN)
    check_subgoals(planned.subgoals, 12)
    go, back = to_subgoals(planned.subgoals)
    target = go.targets[0]
    assert go.kind is SubgoalKind.REACH and target.category == "chair"
    assert target.relation == "next to the window" and target.near == "window"
    (excluded,) = target.excluded
    assert excluded.colour == "red" and excluded.category == ""  # the target's own kind
    assert back.kind is SubgoalKind.RETURN and back.targets == ()
    assert go.describe() == "go to chair, next to the window, not the red one"
    assert back.describe() == "return to the start"


def test_a_landmark_alone_and_a_return_to_a_thing_are_said() -> None:
    planned = reply({"subgoals": [
        {"kind": "go_to", "target": {"description": "plant", "near": "desk"}},
        {"kind": "return", "clause": "go back to the door",
         "target": {"description": "door"}}]})
    go, back = to_subgoals(planned.subgoals)
    assert go.describe() == "go to plant, by the desk"
    assert back.kind is SubgoalKind.RETURN and back.describe() == "return to door"


def test_corners_walls_under_and_between_two_reach_the_subgoals() -> None:
    """The places and relations the rule brain judges on the map (in the corner, against the
    wall, under, between the two) are asked for by the plan prompt, and a plan that gives them
    carries them into the subgoals the decision prompts show."""
    system = render("plan_system", max_subgoals=12)
    for words in ("in the corner", "against the wall", "under the table",
                  "between the two chairs", "a corner or a wall is a place"):
        assert words in " ".join(system.split())
    planned = reply({"subgoals": [
        {"kind": "go_to", "target": {"description": "trash can", "relation": "in the corner"}},
        {"kind": "go_to", "target": {"description": "box", "relation": "under the table",
                                     "near": "table"}},
        {"kind": "go_to", "target": {"description": "table",
                                     "relation": "between the two chairs", "near": "chair"}}]})
    check_subgoals(planned.subgoals, 12)
    corner, under, between = to_subgoals(planned.subgoals)
    assert corner.describe() == "go to trash can, in the corner"
    assert under.targets[0].near == "table" and under.targets[0].category == "box"
    assert under.describe() == "go to box, under the table"
    assert between.describe() == "go to table, between the two chairs"


def test_an_exclusion_of_another_kind_keeps_its_kind() -> None:
    planned = reply({"subgoals": [{"kind": "go_to", "target": {
        "description": "seat", "excluded": [{"description": "sofa"}]}}]})
    (excluded,) = to_subgoals(planned.subgoals)[0].targets[0].excluded
    assert excluded.category == "sofa"


@pytest.mark.parametrize(("plan", "reason"), [
    ({"subgoals": [{"kind": "go_to", "target": {"description": "chair",
                                                "excluded": [{"description": " "}]}}]},
     "subgoal 0 (go_to): exclusion 0 of the target has no description"),
    ({"subgoals": [{"kind": "return", "commands": [{"command": "backward"}]}]},
     "subgoal 0 (return): only a motion subgoal has commands"),
])
def test_a_bad_plan_says_how_to_mend_it(plan: dict[str, Any], reason: str) -> None:
    with pytest.raises(ReplyRejected, match=re.escape(reason)):
        check_subgoals(reply(plan).subgoals, 12)


def test_an_unknown_kind_is_refused_naming_the_kinds() -> None:
    with pytest.raises(ValueError, match="'stop' or 'return'"):
        reply({"subgoals": [{"kind": "count", "target": {"description": "chairs"}}]})


def remembered(category: str, colour: str | None, label: str = "") -> RememberedObject:
    return RememberedObject(category, colour, None, (0.0, 1.0), 0, 0.0, 1.0, 0, label=label)


def test_what_an_exclusion_rules_out() -> None:
    target = to_subgoals(reply(PLAN).subgoals)[0].targets[0]
    (red_one,) = target.excluded
    assert is_excluded(remembered("chair", "red"), red_one, target)
    assert not is_excluded(remembered("chair", "blue"), red_one, target)
    assert not is_excluded(remembered("table", "red"), red_one, target)
    metal_chair = to_subgoals(reply({"subgoals": [{"kind": "go_to", "target": {
        "description": "chair", "excluded": [{"description": "metal one"}]}}]}).subgoals)[0]
    metal = metal_chair.targets[0]
    assert is_excluded(remembered("chair", None, "metal chair"), metal.excluded[0], metal)
    assert not is_excluded(remembered("chair", None, "wooden chair"), metal.excluded[0], metal)


def test_the_way_back_is_offered_over_the_map() -> None:
    paths = {0: [3, 2, 1, 0], 2: [3, 2]}
    home = Home(0, Pose(0.0, 0.0))
    assert home_option(home, 3, paths) == ("- backtrack to Place 0: where you started (a "
                                           "return goes here), 3 steps via 3 -> 2 -> 1 -> 0")
    assert home_option(home, 0, paths) is None  # there already
    door = RememberedObject("door", "brown", None, (1.0, 2.0), 2, 0.0, 1.0, 0, label="door")
    assert seen_from_option(door, 3, paths) == ("- backtrack to Place 2: where you saw the "
                                                "door from (the return goes back to it), 1 "
                                                "step via 3 -> 2")
    assert seen_from_option(door, 2, paths) is None


# ------------------------------------------------------------- against the server
def planner(server: ScriptedServer) -> LlmDecisionCenter:
    return LlmDecisionCenter(ModelClient(load_settings(overrides={
        "base_url": server.base_url, "backoff": 0.01, "timeout": 5.0, "repairs": 2})))


@pytest.mark.slow  # a server
def test_the_plan_prompt_asks_for_each_kind_and_a_bad_exclusion_is_asked_again() -> None:
    empty = {"subgoals": [{"kind": "go_to", "target": {"description": "chair",
                                                       "excluded": [{}]}}]}
    with ScriptedServer({"replies": [json.dumps(empty), json.dumps(PLAN)]}) as server:
        center = planner(server)
        subgoals = center.plan("Go to the chair next to the window that is not red, then come "
                               "back to where you started")
    system = server.requests[0]["body"]["messages"][0]["content"]
    for word in ('"return"', '"near"', '"excluded"', "twice"):
        assert word in system
    schema = json.dumps(server.requests[0]["body"]["response_format"])
    assert '"excluded"' in schema and '"near"' in schema and '"return"' in schema
    (record,) = center.client.drain_calls()
    assert "exclusion 0 of the target has no description" in record["rejected"][0]
    assert [s.kind for s in subgoals] == [SubgoalKind.REACH, SubgoalKind.RETURN]


@pytest.mark.slow  # a server
def test_an_instruction_cut_for_the_prompt_is_a_plan_warning() -> None:
    with ScriptedServer({"replies": [json.dumps(PLAN)]}) as server:
        center = planner(server)
        center.plan("go to the chair " + "and then the window " * 120)
    (warning,) = center.plan_warnings
    assert "the model reads the first 2,000" in warning


# ------------------------------------------------------------------- whole episodes
@pytest.fixture
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-episode-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


def script(plan: dict[str, Any], decisions: list[dict[str, Any]]) -> dict[str, Any]:
    return {"restart": PLAN_RULE, "rules": [
        {"when": PLAN_RULE, "replies": [{"json": plan}]},
        {"when": PER_VIEW_RULE, "replies": [single_view_reply()]},
        {"when": PERCEPTION_RULE, "replies": [perception_reply()]},
        {"when": "prefrontal decision center", "replies": decisions}]}


def episode(tmp_path: Path, instruction: str, plan: dict[str, Any],
            decisions: list[dict[str, Any]], *extra: str) -> tuple[int, Episode]:
    with ScriptedServer(script(plan, decisions)) as server:
        code = main(["run", instruction, "--brain", "llm", *SMALL, "--no-experience",
                     "--out", str(tmp_path / "run"), "--base-url", server.base_url,
                     "--model-backoff", "0.01", *no_reports(tmp_path), *extra])
    return code, read_episode(tmp_path / "run")


def decisions_of(records: Episode) -> list[ModelCall]:
    return [c for s in records.steps for c in s.model_calls if c.purpose == "decision"]


HOME = {"capture": r"backtrack to Place (?P<p>\d+): where you started",
        "content": '{"thought": "back to the start", "subgoal_index": 1, "done": [0], '
                   '"action": "backtrack", "place": ${p}}'}


@pytest.mark.slow  # an episode against the scripted server
@pytest.mark.usefixtures("_offline")
def test_a_return_backtracks_to_the_start_and_is_judged_there(tmp_path: Path) -> None:
    plan = {"subgoals": [{"kind": "go_to", "clause": "walk towards the blue trash can",
                          "target": {"description": "blue trash can", "colour": "blue"}},
                         {"kind": "return", "clause": "come back to where you started"}]}
    away = STOP  # three places out: the plan ends at the start, so this stop is refused
    code, records = episode(tmp_path, "Walk towards the blue trash can, then come back to "
                            "where you started", plan,
                            [move("front"), move("front"), move("front"), away, HOME, STOP],
                            "--max-steps", "8")
    header, summary = records.header, records.summary
    assert code == 0 and summary is not None
    assert header.subgoals == ("go to blue trash can", "return to the start")
    assert header.subgoal_kinds == ("reach", "return")
    assert [g.kind for g in header.goals] == ["point"]  # judged at the start
    calls = decisions_of(records)
    assert "the plan ends back where you started (Place 0), 1.5 m away" in calls[3].rejected[0]
    back = records.steps[3].decision
    assert back is not None and back.action.kind.value == "backtrack"
    assert back.action.place == 0 and back.action.path[-1] == 0
    assert "backtrack to Place 0: where you started" in calls[1].prompt
    assert summary.stopped and summary.success and summary.steps == 5


RED_BIN_AHEAD = {"json": {"subgoals": [
    {"kind": "go_to", "clause": "go to the trash can by the door, not the blue one",
     "target": {"description": "trash can", "relation": "by the door", "near": "door",
                "excluded": [{"description": "blue one", "colour": "blue"}]}}]}}


@pytest.mark.slow  # an episode against the scripted server
@pytest.mark.usefixtures("_offline")
def test_a_ruled_out_object_is_never_stopped_at(tmp_path: Path) -> None:
    route = [move(d) for d in ("front",) * 5 + ("left", "right", "front")]
    turn = decision("macro", commands=["turn_around"], thought="another bin, then")
    code, records = episode(tmp_path, "Go to the trash can by the door, not the blue one",
                            RED_BIN_AHEAD["json"], [*route, STOP, turn],
                            "--perception", "ground-truth",
                            "--max-steps", "9")
    summary = records.summary
    assert code == 0 and summary is not None
    assert records.header.subgoals == ("go to trash can, by the door, not the blue one",)
    last = decisions_of(records)[-1]
    assert "[>] 0. go to trash can, by the door, not the blue one" in last.prompt
    assert "which the instruction rules out (not the blue one)" in last.rejected[0]
    assert "ruled out: not the blue one; never the goal" in last.prompt
    assert all(s.decision is None or s.decision.action.kind.value != "stop"
               for s in records.steps)
    assert not summary.stopped
