"""Built-in scripts for the scripted server: dry-run a model episode with no key.

``brainnav models serve-scripted demo:NAME`` serves one of :data:`DEMOS`; the tests and the
prompt-size benchmark use the same builders. The replies pick their place ids and option
letters out of the request text with ``capture`` patterns, so they follow whatever ids the map
gives.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from brainnav.errors import UsageError

PLAN_RULE = "route planner"  # words of the planning system prompt (step 0, llm brain)
PERCEPTION_RULE = "visual cortex"  # words of the perception system prompt
DECISION_RULE = "prefrontal decision center"  # words of the decision system prompt
MAPGPT_RULE = "Action options"  # words of the MapGPT prompt
MAPGPT_BEGIN = "History: The navigation has just begun"  # MapGPT's first request of an episode


def plan_reply(description: str = "blue trash can", colour: str | None = "blue",
               clause: str = "Find a blue trash can") -> dict[str, Any]:
    """The plan for one target: a single go_to subgoal."""
    return {"json": {"thought": "one target to reach", "subgoals": [
        {"kind": "go_to", "clause": clause, "target": {"description": description,
                                                      "colour": colour}}]}}


def echo_plan() -> dict[str, Any]:
    """A plan of one go_to whose target is the instruction's own words, whatever they are."""
    template = json.dumps({"thought": "one target", "subgoals": [
        {"kind": "go_to", "clause": "WORDS", "target": {"description": "WORDS"}}]})
    return {"capture": r'Instruction: "(?P<i>[^"\\\n]+)',
            "content": template.replace("WORDS", "${i}")}


def view(name: str, objects: list[dict[str, Any]] | None = None, walkable: bool = True,
         free: float = 3.0) -> dict[str, Any]:
    return {"view": name, "description": f"the {name} view", "objects": objects or [],
            "walkable": walkable, "walkable_label": "clear floor" if walkable else "blocked",
            "free_distance_m": free if walkable else 0.2}


def perception_reply(blocked: tuple[str, ...] = ()) -> dict[str, Any]:
    """Four views, every one walkable but ``blocked``, a blue trash can ahead."""
    bin_ahead = [{"name": "blue trash can", "category": "trash can", "colour": "blue",
                  "position": "slightly left", "distance_m": 3.0}]
    return {"content": json.dumps({"views": [
        view(name, bin_ahead if name == "front" else None, walkable=name not in blocked)
        for name in ("front", "right", "back", "left")]})}


def single_view_reply() -> dict[str, Any]:
    """Per-view perception (``--per-view``): the view named in the request, walkable."""
    return {"capture": r"Here is the (?P<v>[a-z]+) view",
            "content": json.dumps(view("VIEW")).replace("VIEW", "${v}")}


PER_VIEW_RULE = "Here is the [a-z]+ view"


def move(direction: str, thought: str = "I head for the blue trash can.") -> dict[str, Any]:
    """Move to the candidate in ``direction``, whatever its id."""
    return {"capture": rf"move to Place (?P<p>\d+) \({direction}",
            "content": json.dumps({"thought": thought, "plan": ["go to the blue trash can"],
                                   "action": "move", "place": 0, "commands": []}
                                  ).replace('"place": 0', '"place": ${p}')}


def decision(action: str, place: int | None = None, commands: list[str] | None = None,
             thought: str = "scripted") -> dict[str, Any]:
    return {"json": {"thought": thought, "plan": ["go to the blue trash can"],
                     "action": action, "place": place, "commands": commands or []}}


STOP = decision("stop", commands=["stop"], thought="I stand by the blue trash can.")
#: The way from the lab's start to the blue trash can (task paper-1), as candidate directions.
LAB_BIN_ROUTE = ("front",) * 5 + ("left", "right", "front")


def brainnav_script(decisions: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """``--brain llm`` on task paper-1: perception sees the bin; decisions walk to it."""
    # every episode of the llm brain begins with one plan request: the route starts over there
    return {"restart": PLAN_RULE, "rules": [
        {"when": PLAN_RULE, "replies": [plan_reply()]},
        {"when": PER_VIEW_RULE, "replies": [single_view_reply()]},
        {"when": PERCEPTION_RULE, "replies": [perception_reply()]},
        {"when": DECISION_RULE,
         "replies": decisions or [*(move(d) for d in LAB_BIN_ROUTE), STOP]}]}


def mapgpt_move(words: str) -> dict[str, Any]:
    return {"capture": rf"'(?P<l>[A-Z])\. {words} to Place",
            "content": '{"Thought": "The trash can is ahead.", "New Planning": "Reach the '
                       'blue trash can.", "Action": "${l}"}'}


MAPGPT_STOP = {"json": {"Thought": "I am by the bin.", "New Planning": "Done.", "Action": "A"}}
_MAPGPT_WORDS = {"front": "go forward", "left": "turn left", "right": "turn right",
                 "back": "turn around"}


def mapgpt_script() -> dict[str, Any]:
    """``--agent mapgpt`` on task paper-1, along the same route."""
    # MapGPT asks no plan first: its first request of an episode says the navigation has
    # just begun, so the route starts over there even after an episode cut short
    return {"restart": MAPGPT_BEGIN, "rules": [{"when": MAPGPT_RULE, "replies": [
        *(mapgpt_move(_MAPGPT_WORDS[d]) for d in LAB_BIN_ROUTE), MAPGPT_STOP]}]}


def explore_script() -> dict[str, Any]:
    """Never stops: BrainNav takes the first unvisited move, else backtracks; MapGPT prefers
    going forward, then left, right, around. For long episodes (the prompt-size benchmark)."""
    template = json.dumps({"thought": "I explore.", "plan": ["explore"], "action": "ACTION",
                           "place": 0, "commands": []})
    explore = {"capture": [r"(?P<a>move) to Place (?P<p>\d+) [^\n]*?, unvisited",
                           r"(?P<a>backtrack) to Place (?P<p>\d+)",
                           r"(?P<a>move) to Place (?P<p>\d+)"],
               "content": template.replace('"ACTION"', '"${a}"').replace(
                   '"place": 0', '"place": ${p}')}
    wander = {"capture": [rf"'(?P<l>[A-Z])\. {w} to Place" for w in
                          ("go forward", "turn left", "turn right", "turn around")],
              "content": '{"Thought": "I explore.", "New Planning": "Explore.", '
                         '"Action": "${l}"}'}
    return {"rules": [{"when": PLAN_RULE, "replies": [echo_plan()]},
                      {"when": PERCEPTION_RULE, "replies": [perception_reply()]},
                      {"when": DECISION_RULE, "replies": [explore]},
                      {"when": MAPGPT_RULE, "replies": [wander]}]}


DEMOS = {"paper-1": brainnav_script, "paper-1-mapgpt": mapgpt_script,
         "explore": explore_script}


def resolve_script(source: str) -> dict[str, Any] | Path:
    """``demo:NAME`` gives a built-in script; anything else is a path."""
    if source.startswith("demo:"):
        name = source.removeprefix("demo:")
        if name not in DEMOS:
            raise UsageError(f"no demo script {name!r}; one of {', '.join(sorted(DEMOS))}")
        return DEMOS[name]()
    return Path(source)
