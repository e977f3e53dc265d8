"""The open world with the ``llm`` brain, against a scripted server on 127.0.0.1.

A fire extinguisher (a kind the old 17-noun ontology never had) stands in a room; the model
plans the instruction, the scripted vision model names what the simulator shows in the view
that actually faces it ("red fire extinguisher", metal, small, at its true distance and
bearing), memory keeps it by its label, and the scripted decision model walks to it and
stops; the judge decides. The rule parser is never called on this path.
"""

from __future__ import annotations

import json
import math
import re
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from brainnav import RunOptions
from brainnav.cli.main import main
from brainnav.decision.llm import LlmDecisionCenter
from brainnav.decision.llm_plan import PlanReply
from brainnav.episode import Episode, ModelCall, read_episode
from brainnav.errors import ModelReplyError, UsageError
from brainnav.models import ModelClient
from brainnav.models.config import load_settings
from brainnav.models.demo import PLAN_RULE, STOP, brainnav_script, move, plan_reply
from brainnav.models.scripted import Answer, ScriptedServer, request_text
from brainnav.robots.sim import SimRobot
from brainnav.run.runner import run_episode
from brainnav.tasks.task import Task
from brainnav.types import MacroAction, Observation, SubgoalKind
from quick_runs import no_reports

SMALL = ["--width", "64", "--height", "48"]
EXTINGUISHER = "extinguisher"  # its object id in the scene


@pytest.fixture(autouse=True)
def _offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-dummy-open-world-key")
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("BRAINNAV_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", "/nonexistent-brainnav-test")


@pytest.fixture
def no_rule_parser() -> Iterator[list[str]]:
    """Every loaded reference to the rule brain's parser replaced by a spy that fails the
    test if called: the llm path must never reach it. A module imported during the test
    takes a spy too, so afterwards every spy found anywhere is put back, not only those
    patched here."""
    import brainnav.language as language

    calls: list[str] = []

    def spy_for(original: Any) -> Any:
        def spy(text: str, *args: Any, **kwargs: Any) -> Any:
            calls.append(text)
            raise AssertionError(f"the rule parser was called on {text!r}")

        return spy

    spies = {id(f): (f, spy_for(f)) for f in (getattr(language, n, None)
                                              for n in ("parse", "parse_instruction")) if f}
    _swap({key: spy for key, (_, spy) in spies.items()})
    try:
        yield calls
    finally:
        _swap({id(spy): original for original, spy in spies.values()})


def _swap(replacements: dict[int, Any]) -> None:
    """Replace, in every loaded brainnav module, each value whose id is a key."""
    for name, module in list(sys.modules.items()):
        if name.startswith("brainnav") and module is not None:
            for attr, value in list(vars(module).items()):
                if id(value) in replacements:
                    setattr(module, attr, replacements[id(value)])


def test_the_spy_catches_the_rule_brain(no_rule_parser: list[str]) -> None:
    """The spy is no dummy: the rule brain's planning does reach it."""
    from brainnav.decision.rule import RuleDecisionCenter, RuleSettings

    with pytest.raises(AssertionError, match="the rule parser was called"):
        RuleDecisionCenter(RuleSettings()).plan("Find a blue trash can")
    assert no_rule_parser == ["Find a blue trash can"]


# ----------------------------------------------------------------------------- the scene
def scene_file(tmp_path: Path) -> Path:
    """A 7 x 7 m office: the extinguisher ahead on the right, out of the front view's middle,
    with a desk, a chair and a bin about."""
    scene = {
        "name": "extinguisher-office",
        "description": "an office with a fire extinguisher",
        "start": {"x": 0.0, "y": 0.0, "heading": 0},
        "rooms": [{"name": "office", "x": -3.5, "y": -2.0, "width": 7.0, "depth": 7.0}],
        "objects": [
            {"id": EXTINGUISHER, "category": "fire_extinguisher", "x": 2.0, "y": 3.0,
             "label": "red fire extinguisher", "attributes": ["metal", "small"]},
            {"id": "desk", "category": "table", "colour": "wood", "x": -2.5, "y": 2.5},
            {"id": "chair", "category": "chair", "colour": "black", "x": -1.8, "y": 2.5},
            {"id": "bin", "category": "trash_can", "colour": "blue", "x": -3.0, "y": -1.5},
        ],
    }
    path = tmp_path / "office.yaml"
    path.write_text(yaml.safe_dump(scene), encoding="utf-8")
    return path


# --------------------------------------------------------------------- the scripted model
class Sight:
    """The last observation the simulator made (its truth is what the scripted vision model
    "sees"; the agent's own modules never read it)."""

    def __init__(self) -> None:
        self.last: Observation | None = None


@pytest.fixture
def sight(monkeypatch: pytest.MonkeyPatch) -> Sight:
    seen = Sight()
    original = SimRobot.capture

    def capture(self: SimRobot) -> Observation:
        seen.last = original(self)
        return seen.last

    monkeypatch.setattr(SimRobot, "capture", capture)
    return seen


PLAN = {"thought": "one target: the fire extinguisher", "subgoals": [
    {"kind": "go_to", "clause": "Find the red fire extinguisher",
     "target": {"description": "red fire extinguisher", "colour": "red",
                "attributes": ["metal"], "relation": None}}]}
_POSITION = re.compile(r"position \((-?\d+\.\d), (-?\d+\.\d)\)")
_REMEMBERED = re.compile(r"- red fire extinguisher[^\n]* at \((-?\d+\.\d), (-?\d+\.\d)\)")
_MOVE = re.compile(r"- move to Place (\d+) \((\w+), heading [^\n]* at \((-?\d+\.\d), "
                   r"(-?\d+\.\d)\), (visited|unvisited)")


class OpenWorldModel(ScriptedServer):
    """Plans, sees and decides like a capable model would, from the request and the scene."""

    def __init__(self, sight: Sight, decide: Any = None) -> None:
        super().__init__({"replies": ["unused"]})
        self.sight = sight
        self.decide_hook = decide
        self.step = 0

    def answer(self, body: dict[str, Any], headers: dict[str, str]) -> Answer:
        text = request_text(body)
        with self._lock:
            self.requests.append({"body": body, "headers": headers})
        if PLAN_RULE in text:
            content = json.dumps(PLAN)
        elif "visual cortex" in text:
            content = json.dumps(self.perception())
        else:
            content = json.dumps((self.decide_hook or self.decision)(text))
            self.step += 1
        return Answer(200, {"id": "chatcmpl-open-world", "object": "chat.completion",
                            "model": "scripted", "choices": [{"index": 0, "message": {
                                "role": "assistant", "content": content},
                                "finish_reason": "stop"}],
                            "usage": {"prompt_tokens": 100, "completion_tokens": 20,
                                      "total_tokens": 120}})

    def perception(self) -> dict[str, Any]:
        observation = self.sight.last
        assert observation is not None and observation.truth is not None
        views = []
        for view, truth in zip(observation.views, observation.truth.views, strict=True):
            # the scene's own words for what the camera shows, as a capable model names it
            objects = [{"name": s.label or s.category.replace("_", " "),
                        "category": s.category.replace("_", " "), "colour": s.colour,
                        "material": next(iter(s.attributes), None),
                        "size": s.attributes[1] if len(s.attributes) > 1 else None,
                        "position": _where(s.bearing), "bearing_deg": round(s.bearing, 1),
                        "distance_m": round(s.distance, 2)}
                       for s in truth.objects if s.visible_fraction >= 0.2]
            free = min(truth.free_distance, 10.0)
            views.append({"view": view.direction.label, "description": "an office",
                          "objects": objects, "walkable": free >= 0.6,
                          "walkable_label": "clear floor" if free >= 0.6 else "blocked",
                          "free_distance_m": round(free, 2)})
        return {"views": views}

    def decision(self, text: str) -> dict[str, Any]:
        here = _POSITION.search(text)
        assert here is not None
        x, y = float(here[1]), float(here[2])
        target = _REMEMBERED.search(text)
        moves = [(int(m[1]), float(m[3]), float(m[4]), m[5]) for m in _MOVE.finditer(text)]
        if target is not None:
            tx, ty = float(target[1]), float(target[2])
            if math.dist((x, y), (tx, ty)) <= 0.75:
                return {"thought": "I stand by the red fire extinguisher.", "subgoal_index": 0,
                        "done": [0], "action": "stop", "commands": ["stop"]}
            place = min(moves, key=lambda m: math.dist(m[1:3], (tx, ty)))[0]
            return {"thought": "The red fire extinguisher is that way.", "subgoal_index": 0,
                    "action": "move", "place": place}
        fresh = [m for m in moves if m[3] == "unvisited"] or moves
        return {"thought": "I look around for a fire extinguisher.", "subgoal_index": 0,
                "action": "move", "place": fresh[0][0]}


def _where(bearing: float) -> str:
    if abs(bearing) <= 6:
        return "center"
    side = "right" if bearing > 0 else "left"
    return f"slightly {side}" if abs(bearing) <= 20 else side


def task_for(path: Path, instruction: str = "Find the red fire extinguisher.") -> Task:
    return Task("open-world-1", str(path), "targeted-search", instruction,
                ({"object": EXTINGUISHER},), max_steps=20)


def options(server: ScriptedServer, out: Path) -> RunOptions:
    """No reports: the tests read the episode log."""
    return RunOptions(brain="llm", out=out, experience=False, reports=False, width=64,
                      height=48, extras={"model": {"base_url": server.base_url,
                                                   "backoff": 0.01, "retries": 1}})


def calls(records: Episode, purpose: str) -> list[ModelCall]:
    return [c for s in records.steps for c in s.model_calls if c.purpose == purpose]


# ------------------------------------------------------------------------ end to end
@pytest.mark.slow  # a server
def test_a_fire_extinguisher_is_planned_perceived_remembered_and_reached(
        tmp_path: Path, sight: Sight, no_rule_parser: list[str]) -> None:
    with OpenWorldModel(sight) as server:
        summary = run_episode(None, options(server, tmp_path / "run"),
                              task=task_for(scene_file(tmp_path)))
    records = read_episode(tmp_path / "run")
    assert no_rule_parser == []
    # planned, by the model, once
    assert records.header.perception == "vlm" and records.header.decision == "llm"
    (planning,) = calls(records, "plan")
    assert planning.parsed_reply is not None and planning.parsed_reply["subgoals"][0][
        "target"]["description"] == "red fire extinguisher"
    assert records.header.subgoals == ("go to red fire extinguisher",)
    # perceived in the view that faces it, in free words with attributes
    first = records.steps[0]
    seen = {v.direction: o for v in first.perception for o in v.objects
            if o.category == "fire_extinguisher"}
    assert len(seen) == 1, "the extinguisher is in exactly one of the first four views"
    ((direction, obj),) = seen.items()
    assert obj.label == "red fire extinguisher" and obj.category == "fire_extinguisher"
    assert obj.colour == "red" and obj.distance is not None and 2.0 < obj.distance < 4.0
    view_heading = first.perception[int(direction)].heading
    true_heading = math.degrees(math.atan2(2.0, 3.0))  # from the start, clockwise from north
    assert abs(((view_heading + obj.bearing) - true_heading + 180) % 360 - 180) < 20
    assert "metal" in first.perception[int(direction)].description
    # remembered by its label, and what the decision model read
    assert "red fire extinguisher" in records.steps[1].recall
    decisions = calls(records, "decision")
    recalled = decisions[1].prompt.split("Memory recalls:")[1]
    assert "- red fire extinguisher (metal, small) at (" in recalled
    assert "Remembered things like your current target (red fire extinguisher):\n" \
        "- red fire extinguisher (metal, small) at (" in recalled
    # reached: the model stopped by it and the judge agrees
    assert summary.success is True and summary.stopped is True
    assert summary.steps >= 3
    last = records.steps[-1].decision
    assert last is not None and last.action.kind.value == "stop"
    assert last.plan == ("[x] 0. go to red fire extinguisher (metal)",)


@pytest.mark.slow  # a server
def test_a_target_in_no_vocabulary_is_planned_and_asked_about(
        tmp_path: Path, no_rule_parser: list[str]) -> None:
    """`brainnav run "Find the theremin by the piano" --brain llm` reaches the model: planned
    with a target known only by its words, and the model is asked every step."""
    script = brainnav_script([STOP])
    script["rules"][0] = {"when": PLAN_RULE, "replies": [{"json": {"subgoals": [
        {"kind": "go_to", "clause": "Find the theremin by the piano",
         "target": {"description": "theremin", "attributes": ["wooden", "small"],
                    "relation": "by the piano"}}]}}]}
    with ScriptedServer(script) as server:
        code = main(["run", "Find the theremin by the piano", "--brain", "llm", *SMALL,
                     "--no-experience", "--out", str(tmp_path / "run"), "--base-url",
                     server.base_url, "--max-steps", "1", *no_reports(tmp_path)])
    assert code == 0 and no_rule_parser == []
    names = [r["body"]["response_format"]["json_schema"]["name"] for r in server.requests]
    assert names == ["PlanReply", "PerceptionReply", "DecisionReply"]
    prompt = server.requests[2]["body"]["messages"][1]["content"]
    assert "[>] 0. go to theremin (wooden, small), by the piano" in prompt
    assert read_episode(tmp_path / "run").header.subgoals == ("go to theremin, by the piano",)


@pytest.mark.slow  # a server
def test_find_the_fire_extinguisher_no_longer_exits_2_before_the_model_is_asked(
        tmp_path: Path, no_rule_parser: list[str]) -> None:
    script = brainnav_script([STOP])
    script["rules"][0] = {"when": PLAN_RULE, "replies": [plan_reply(
        "fire extinguisher", None, "Find the fire extinguisher")]}
    with ScriptedServer(script) as server:
        code = main(["run", "Find the fire extinguisher", "--brain", "llm", *SMALL,
                     "--no-experience", "--out", str(tmp_path / "run"), "--base-url",
                     server.base_url, "--max-steps", "1", *no_reports(tmp_path)])
    assert code == 0 and no_rule_parser == []
    assert 'Instruction: "Find the fire extinguisher"' in request_text(server.requests[0]["body"])


# ------------------------------------------------------------------------- revision
@pytest.mark.slow  # a server
def test_the_model_revises_the_plan_when_the_scene_contradicts_it(tmp_path: Path) -> None:
    """The plan says the bin is behind; the model sees it ahead, revises (with a reason), and
    the record and the next prompt show the revised plan with its markers."""
    behind = {"json": {"subgoals": [
        {"kind": "motion", "clause": "turn around",
         "commands": [{"command": "turn_around"}]},
        {"kind": "go_to", "clause": "find the blue bin behind you",
         "target": {"description": "blue trash can", "colour": "blue",
                    "relation": "behind you"}}]}}
    revise = {"capture": r"move to Place (?P<p>\d+) \(front", "content": json.dumps({
        "thought": "The blue trash can is ahead, not behind: no need to turn around.",
        "revised_plan": {"reason": "the blue trash can is ahead of the robot, not behind it",
                         "subgoals": [{"kind": "go_to", "target": {
                             "description": "blue trash can", "colour": "blue",
                             "relation": "straight ahead"}, "distance_m": 3.0},
                                      {"kind": "stop", "clause": "and wait there"}]},
        "subgoal_index": 0, "action": "move", "place": 0}).replace('"place": 0',
                                                                   '"place": ${p}')}
    bad_index = {"json": {"thought": "done", "subgoal_index": 7, "action": "stop",
                          "commands": ["stop"]}}
    finish = {"json": {"thought": "I wait by the bin.", "subgoal_index": 1, "done": [0, 1],
                       "action": "stop", "commands": ["stop"]}}
    no_target = {"json": {"thought": "revise", "action": "stop", "commands": ["stop"],
                          "revised_plan": {"reason": "the bin is gone",
                                           "subgoals": [{"kind": "go_to"}]}}}
    script = brainnav_script([no_target, revise, bad_index, finish])
    script["rules"][0] = {"when": PLAN_RULE, "replies": [behind]}
    with ScriptedServer(script) as server:
        code = main(["run", "--task", "paper-1", "--brain", "llm", *SMALL, "--no-experience",
                     "--out", str(tmp_path / "run"), "--base-url", server.base_url,
                     "--max-steps", "3", "--model-backoff", "0.01", *no_reports(tmp_path)])
    records = read_episode(tmp_path / "run")
    assert code == 0
    first, second = (s.decision for s in records.steps[:2])
    assert first is not None and second is not None
    assert first.plan == (
        "[>] 0. go to blue trash can, straight ahead (3 m)", "[ ] 1. stop here",
        "plan revised at step 0: the blue trash can is ahead of the robot, not behind it")
    assert first.action.kind.value == "move"
    # a revised plan is checked like the plan: refused, asked again, never half applied
    assert "subgoal 0 (go_to) needs a target" in calls(records, "decision")[0].rejected[0]
    # the second reply named a subgoal the revised plan does not have: refused, asked again
    call = calls(records, "decision")[1]
    assert "subgoal 7 is not in the plan: its subgoals are 0 to 1" in call.rejected[0]
    assert second.plan[:2] == ("[x] 0. go to blue trash can, straight ahead (3 m)",
                               "[x] 1. stop here")
    assert second.subgoal_index == 1
    prompt = calls(records, "decision")[1].prompt
    assert "[>] 0. go to blue trash can, straight ahead (3 m)\n[ ] 1. stop here" in prompt
    assert "You revised the plan before:\n- at step 0: the blue trash can is ahead" in prompt
    assert "turn_around" not in prompt.split("Plan (")[1].split("Step 1")[0]


# ---------------------------------------------------------------------- bad plans
def planner(server: ScriptedServer, repairs: int = 2) -> LlmDecisionCenter:
    return LlmDecisionCenter(ModelClient(load_settings(overrides={
        "base_url": server.base_url, "backoff": 0.01, "timeout": 5.0, "repairs": repairs})))


VALID = json.dumps(PLAN)


@pytest.mark.slow  # a server
@pytest.mark.parametrize(("bad", "reason"), [
    ('{"subgoals": [{"kind": "go_to", "target": {"description": "red', "not valid JSON"),
    (json.dumps({"subgoals": [{"kind": "teleport", "target": {"description": "x"}}]}),
     "subgoals.0.kind: Input should be 'go_to', 'pass', 'follow', 'along', 'motion', 'stop' "
     "or 'return'"),
    (json.dumps({"subgoals": []}), "subgoals: List should have at least 1 item"),
    (json.dumps({"subgoals": [{"kind": "go_to"}]}), "subgoal 0 (go_to) needs a target"),
    (json.dumps({"subgoals": [{"kind": "motion"}]}), "subgoal 0 (motion) needs its literal"),
])
def test_a_bad_plan_is_repaired_then_accepted(bad: str, reason: str) -> None:
    with ScriptedServer({"replies": [bad, VALID]}) as server:
        center = planner(server)
        subgoals = center.plan("Find the red fire extinguisher")
    assert [s.kind for s in subgoals] == [SubgoalKind.REACH]
    (record,) = center.client.drain_calls()
    assert record["purpose"] == "plan" and record["replies"] == 2
    assert reason in record["rejected"][0]
    repair = server.requests[1]["body"]["messages"][-1]["content"]
    assert repair.startswith("Your reply was not accepted: ") and reason in repair


@pytest.mark.slow  # a server
def test_a_plan_that_stays_bad_is_one_clear_error(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    empty = json.dumps({"subgoals": []})
    with ScriptedServer({"replies": [empty]}) as server:
        with pytest.raises(ModelReplyError, match=r"plan model .* 3 tries.*at least 1 item"):
            planner(server).plan("Find the red fire extinguisher")
        assert len(server.requests) == 3
    with ScriptedServer({"replies": [empty]}) as server:
        code = main(["run", "Find the red fire extinguisher", "--brain", "llm", *SMALL,
                     "--no-experience", "--out", str(tmp_path / "run"), "--base-url",
                     server.base_url, "--model-repairs", "1"])
        assert len(server.requests) == 2  # asked twice, and nothing else: nothing moved
    err = capsys.readouterr().err
    assert code == ModelReplyError.exit_code and err.count("\n") == 1
    assert re.search(r"the plan model \(.*\) gave no acceptable reply in 2 tries", err)
    assert not (tmp_path / "run" / "episode.jsonl").exists()


@pytest.mark.slow  # a server
def test_an_empty_instruction_is_refused_before_any_model_is_asked() -> None:
    with ScriptedServer({"replies": [VALID]}) as server:
        with pytest.raises(UsageError, match="the instruction is empty"):
            planner(server).plan("  \n ")
        assert server.requests == []


# ------------------------------------------------------------------- the plan's words
def test_every_kind_maps_to_subgoals_with_free_words() -> None:
    reply = PlanReply.model_validate({"subgoals": [
        {"kind": "motion", "clause": "turn left and go 2 metres",
         "commands": [{"command": "turn_left"}, {"command": "forward", "distance_m": 2}]},
        {"kind": "pass", "target": {"description": "the big printer", "attributes": ["grey"]}},
        {"kind": "along", "clause": "follow the wall until the end of the hallway"},
        {"kind": "go_to", "target": {"description": "fire extinguisher next to the door",
                                     "colour": "red", "relation": "second on the left"},
         "distance_m": 1.5},
        {"kind": "follow", "target": {"description": "man in a green jacket"}},
        {"kind": "go_to", "target": {"description": "door handle"}},
        {"kind": "go_to", "target": {"description": "lava lamp"}},
        {"kind": "stop", "clause": "wait there"}]})
    from brainnav.decision.llm_plan import to_subgoals

    motion, passing, along, reach, follow, handle, lamp, stop = to_subgoals(reply.subgoals)
    assert motion.kind is SubgoalKind.MOTIONS
    assert [(m.action, m.distance_m) for m in motion.motions] == [
        (MacroAction.TURN_LEFT, None), (MacroAction.FORWARD, 2.0)]
    assert motion.commands(0.5) == (MacroAction.TURN_LEFT,) + (MacroAction.FORWARD,) * 4
    assert passing.kind is SubgoalKind.PASS and passing.targets[0].attributes == ("grey",)
    assert along.kind is SubgoalKind.ALONG and along.targets == ()
    target = reach.targets[0]
    assert target.category == "fire_extinguisher" and target.colour == "red"
    assert target.text == "fire extinguisher next to the door"
    assert target.relation == "second on the left" and reach.distance_m == 1.5
    assert follow.kind is SubgoalKind.FOLLOW and follow.targets[0].category == "person"
    # a kind named only as a qualifier is not the target's kind: never forced into one
    assert handle.targets[0].category == "" and handle.targets[0].text == "door handle"
    # a kind that fits is kept, and the words stay as said
    assert lamp.targets[0].category == "lamp" and lamp.describe() == "go to lava lamp"
    assert reach.describe() == "go to fire extinguisher next to the door, second on the left"
    assert stop.kind is SubgoalKind.STOP


@pytest.mark.slow  # a server
def test_the_step_prompt_stays_bounded_with_a_long_plan(tmp_path: Path) -> None:
    twelve = {"json": {"subgoals": [
        {"kind": "go_to", "target": {"description": f"landmark number {i}"}}
        for i in range(12)]}}
    script = brainnav_script([move("front"), STOP])
    script["rules"][0] = {"when": PLAN_RULE, "replies": [twelve]}
    with ScriptedServer(script) as server:
        center = LlmDecisionCenter(ModelClient(load_settings(overrides={
            "base_url": server.base_url})), limits=_limits(subgoals=12))
        center.plan("a long tour " * 500)
        center.limits = _limits(subgoals=4)
        lines = center.book.lines(center.limits.subgoals)
    sent = request_text(server.requests[0]["body"])
    assert "more characters cut" in sent and len(sent) < 6000
    assert lines[0] == "[>] 0. go to landmark number 0" and len(lines) == 5
    assert lines[-1] == "(8 later subgoals not shown)"


@pytest.mark.slow  # a server
def test_revisions_are_kept_whole_and_recalled_bounded() -> None:
    from brainnav.decision.llm_plan import PlanBook
    from brainnav.types import Subgoal

    book = PlanBook()
    book.start((Subgoal(SubgoalKind.STOP, "wait"),))
    for step in range(6):
        book.revise(step, f"reason {step}", (Subgoal(SubgoalKind.STOP, f"wait {step}"),))
    assert [r.reason for r in book.revisions] == [f"reason {i}" for i in range(6)]
    assert book.revisions[0].before == ("[>] 0. stop here",)
    assert book.record()[-1] == "plan revised at step 5: reason 5"
    with ScriptedServer({"replies": [VALID]}) as server:
        center = planner(server)
    center.book = book
    text = center._revisions_text()
    assert text.startswith("You revised the plan before (3 earlier revisions not shown):")
    assert text.count("\n- at step") == 3 and text.endswith("- at step 5: reason 5")


def _limits(**changes: Any) -> Any:
    from brainnav.decision.llm import PromptLimits

    return PromptLimits(**changes)


# ------------------------------------------------------------------ free-text perception
def test_the_vision_models_words_are_kept_and_grounded_only_where_they_fit() -> None:
    from brainnav.perception.vlm import SeenObject, _ground_object

    extinguisher = _ground_object(SeenObject(
        name="red fire extinguisher", category="fire extinguisher", colour="red",
        material="Metal", size="small", attributes=["wall-mounted"], position="right",
        bearing_deg=27.5, distance_m=2.4))
    assert extinguisher.label == "red fire extinguisher"
    assert extinguisher.category == "fire_extinguisher" and extinguisher.in_ontology
    assert extinguisher.colour == "red" and extinguisher.distance == 2.4
    assert extinguisher.bearing == 27.5  # the finer bearing wins over the position word
    assert extinguisher.attributes == ("red", "metal", "small", "wall-mounted")
    theremin = _ground_object(SeenObject(name="black theremin", category="", colour="black",
                                         position="slightly left"))
    assert theremin.category == "theremin" and not theremin.in_ontology
    assert theremin.label == "black theremin" and theremin.bearing == -12.0
    # a kind named only in a qualifier is not the thing's kind
    handle = _ground_object(SeenObject(name="brass handle of the door", category="door handle"))
    assert handle.category == "door_handle" and not handle.in_ontology
    bin_ = _ground_object(SeenObject(name="blue plastic bin", category="bin"))
    assert bin_.category == "trash_can" and bin_.colour == "blue"


def test_the_perception_prompt_asks_for_free_words_and_attributes() -> None:
    from brainnav.models.prompts import render
    from brainnav.perception.vlm import ViewReport

    text = render("perception_system", step_length=0.5)
    for words in ("in your own words", "material", "size", "a fixed list"):
        assert words in text
    fields = ViewReport.model_json_schema()["$defs"]["SeenObject"]["properties"]
    assert {"name", "category", "colour", "material", "size", "attributes", "position",
            "bearing_deg", "distance_m"} <= set(fields)


@pytest.mark.slow  # a server
def test_a_refused_move_is_told_to_the_model() -> None:
    """The depth veto reaches the decision prompt in words."""
    import dataclasses

    import numpy as np

    from brainnav.decision.llm import build_options
    from brainnav.testing.contracts import first_step_context
    from brainnav.types import Direction, Perception, Pose, View, ViewPerception

    views = tuple(View(d, d.offset, np.zeros((4, 4, 3), dtype=np.uint8)) for d in Direction)
    seen = Perception(tuple(ViewPerception(d, d.offset, (), True, 3.0) for d in Direction))
    context = first_step_context(Observation(views, Pose(0, 0, 0)), seen)
    told = dataclasses.replace(context, depth_veto="depth: an obstacle 0.3 m ahead on the front "
                               "view")
    with ScriptedServer({"replies": [VALID]}) as server:
        center = planner(server)
        center.plan("Find the red fire extinguisher")
    assert "not carried out" not in center.prompt(context, build_options(context.map))
    prompt = center.prompt(told, build_options(told.map))
    assert "Your last move was not carried out: depth: an obstacle 0.3 m ahead on the front " \
        "view. Choose another way." in prompt
