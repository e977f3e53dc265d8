"""The ``llm`` decision centre: a language model reasons and chooses (the paper's PDC).

The prompt carries the instruction and its subgoal plan, the recent history, the trajectory,
the dual map near the robot (connectivity *and* coordinates and absolute headings, which the
paper's own code never showed its model), the perception, what memory recalls and the options:
adjacent candidate places with direction words, backtracking to a named place with its path
length, literal motion commands, stop. Every part is capped (recent history, nearest places),
so the prompt stays the same size however long the episode runs.

The reply (thought, updated plan, action, motion commands) is checked against the options and
the map: an unknown or blocked place, or commands that do not lead to the chosen place, are
refused and the model is asked again with the reason; after the client's repairs run out the
step fails with :class:`~brainnav.errors.ModelReplyError`. A bad reply never becomes a stop or
another move.

``plan()`` does not parse: it returns the instruction itself as one subgoal in words, with no
closed vocabulary, so whatever the instruction names reaches the model ("find the fire
extinguisher"). The model reads the instruction every step and rewrites the plan in its own
words (``plan`` in its reply).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal

from pydantic import BaseModel, Field

from brainnav.decision.base import DecisionContext
from brainnav.errors import UsageError
from brainnav.interfaces import Capability
from brainnav.mapping import Candidate, MapState
from brainnav.models import ModelClient, ReplyRejected
from brainnav.models.prompts import render
from brainnav.types import Action, ActionKind, Decision, MacroAction, Subgoal, heading_of

Command = Literal["forward", "backward", "turn_left", "turn_right", "turn_around", "stop"]
_COMPASS = ("north", "north-east", "east", "south-east", "south", "south-west", "west",
            "north-west")


class DecisionReply(BaseModel):
    thought: str
    plan: list[str] = Field(default_factory=list)
    subgoal_index: int = Field(default=0, ge=0)
    action: Literal["move", "backtrack", "macro", "stop"]
    place: int | None = None
    commands: list[Command] = Field(default_factory=list)


@dataclass(frozen=True, slots=True)
class PromptLimits:
    """How much of the past the prompt shows (this is what keeps it bounded)."""

    history: int = 8
    trajectory: int = 15
    map_places: int = 12
    frontier: int = 6
    backtracks: int = 4
    objects: int = 8


@dataclass
class Options:
    """What the robot may do from here, derived from the map (the check uses the same)."""

    moves: dict[int, Candidate] = field(default_factory=dict)
    blocked: dict[int, tuple[Candidate, str]] = field(default_factory=dict)
    paths: dict[int, list[int]] = field(default_factory=dict)  # place -> shortest path
    unvisited: set[int] = field(default_factory=set)


def heading_words(heading: float) -> str:
    return f"{heading:.0f}° ({_COMPASS[round(heading / 45.0) % 8]})"


def build_options(state: MapState) -> Options:
    options = Options(unvisited={p.id for p in state.places if not p.visited})
    for candidate in state.candidates:
        if not candidate.walkable:
            options.blocked[candidate.place] = (
                candidate, f"the {candidate.direction.label} view is blocked at "
                f"{candidate.free_distance:.1f} m")
        elif not state.navigable(candidate):
            options.blocked[candidate.place] = (candidate, "the robot collided on this way")
        else:
            options.moves[candidate.place] = candidate
    options.paths = {p: list(path) for p, path in state.paths_from(state.current).items()
                     if p != state.current}
    return options


class LlmDecisionCenter:
    name = "llm"
    # it reads the perception's words, not images
    requires: ClassVar[frozenset[Capability]] = frozenset()

    def __init__(self, client: ModelClient, limits: PromptLimits | None = None) -> None:
        self.client = client
        self.limits = limits or PromptLimits()
        self.calls = 0
        self._subgoals: tuple[Subgoal, ...] = ()
        self._history: list[str] = []
        self._plan: tuple[str, ...] = ()
        self._subgoal = 0

    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        """The instruction as one subgoal in words: the model plans, not a parser."""
        if not instruction.strip():
            raise UsageError("the instruction is empty; say where to go, e.g. "
                             "'Find a blue trash can'")
        self._subgoals = (Subgoal.in_words(instruction),)
        self._history, self._subgoal = [], 0
        self._plan = tuple(s.describe() for s in self._subgoals)
        return self._subgoals

    def decide(self, context: DecisionContext) -> Decision:
        if not self._subgoals:
            self.plan(context.instruction)
        if context.last_collided and self._history:
            self._history[-1] += " (blocked: the robot collided and came back)"
        options = build_options(context.map)
        messages = [{"role": "system", "content": render(
                        "decision_system", step_length=f"{context.step_length:g}")},
                    {"role": "user", "content": self.prompt(context, options)}]
        self.calls += 1
        reply = self.client.complete(messages, DecisionReply, purpose="decision",
                                     check=lambda r: self.check(r, context, options))
        decision = self._decision(reply, context, options)
        self._history.append(f"step {context.step}: {decision.action.describe()} "
                             f"[{', '.join(c.value for c in decision.commands) or 'path'}]")
        return decision

    # ------------------------------------------------------------------ the check
    def check(self, reply: DecisionReply, context: DecisionContext, options: Options) -> None:
        """Refuse a reply the robot cannot carry out, saying what it may do instead."""
        moves = sorted(options.moves)
        if reply.action in ("move", "backtrack") and reply.place is None:
            raise ReplyRejected(f"a {reply.action} needs a place id; walkable places: {moves}")
        if reply.action == "move":
            self._check_move(reply, options, moves)
        elif reply.action == "backtrack":
            assert reply.place is not None
            if reply.place == context.map.current:
                raise ReplyRejected(f"you are already at Place {reply.place}")
            if reply.place not in options.paths:
                raise ReplyRejected(f"Place {reply.place} is not on the map or no known path "
                                    f"leads there; known reachable places: "
                                    f"{sorted(options.paths)[:20]}")
        elif reply.action == "macro" and (not reply.commands or "stop" in reply.commands):
            raise ReplyRejected("a macro needs motion commands (forward, backward, "
                                "turn_left, turn_right, turn_around); to stop, use stop")

    def _check_move(self, reply: DecisionReply, options: Options, moves: list[int]) -> None:
        assert reply.place is not None
        if reply.place in options.blocked:
            candidate, why = options.blocked[reply.place]
            raise ReplyRejected(f"Place {reply.place} ({candidate.direction.label}) is blocked: "
                                f"{why}. Choose a walkable place {moves}, backtrack, or stop")
        if reply.place not in options.moves:
            raise ReplyRejected(f"Place {reply.place} is not an adjacent candidate; you can move "
                                f"to {moves}, or backtrack to a place further away")
        expected = [c.value for c in options.moves[reply.place].commands]
        given = [c for c in reply.commands if c != "stop"]
        if given and given != expected:
            raise ReplyRejected(f"to reach Place {reply.place} "
                                f"({options.moves[reply.place].direction.label}) the commands "
                                f"are {expected}, not {reply.commands}")

    def _decision(self, reply: DecisionReply, context: DecisionContext,
                  options: Options) -> Decision:
        self._subgoal = min(reply.subgoal_index, max(len(self._subgoals) - 1, 0))
        self._plan = tuple(reply.plan) or self._plan
        if reply.action == "move":
            assert reply.place is not None
            action = Action(ActionKind.MOVE, reply.place)
            commands = options.moves[reply.place].commands
        elif reply.action == "backtrack":
            assert reply.place is not None
            path = tuple(options.paths[reply.place])
            action, commands = Action(ActionKind.BACKTRACK, reply.place, path), ()
        elif reply.action == "macro":
            action = Action(ActionKind.MACRO)
            commands = tuple(MacroAction.parse(c) for c in reply.commands)
        else:
            action, commands = Action(ActionKind.STOP), (MacroAction.STOP,)
        return Decision(thought=reply.thought.strip(), plan=self._plan, action=action,
                        commands=commands, subgoal_index=self._subgoal)

    # ----------------------------------------------------------------- the prompt
    def prompt(self, context: DecisionContext, options: Options) -> str:
        state, pose = context.map, context.pose
        return render(
            "decision_user", instruction=context.instruction,
            subgoals="\n".join(f"{i}. {s.describe()}" for i, s in enumerate(self._subgoals)),
            previous_plan="; ".join(self._plan) or "none yet",
            step=context.step, steps_left=context.steps_left, place=state.current,
            position=f"({pose.x:.1f}, {pose.y:.1f})" if state.has_coordinates else "unknown",
            heading=heading_words(pose.heading),
            collision="Your last move was blocked: the robot collided and backed out."
            if context.last_collided else "",
            trajectory=self._trajectory(context.recall.path),
            history="\n".join(self._history[-self.limits.history:]) or "none: this is the start",
            map=self._map_text(state, options), frontier=self._frontier(options),
            perception=self._perception_text(context),
            recall=self._recall_text(context), options=self._options_text(state, options))

    def _trajectory(self, path: tuple[int, ...]) -> str:
        shown = path[-self.limits.trajectory:]
        text = "Place " + " ".join(map(str, shown))
        return text if len(shown) == len(path) else f"... {text} ({len(path)} places in all)"

    def _map_text(self, state: MapState, options: Options) -> str:
        visited = {p.id for p in state.places if p.visited}
        near = [p for p in sorted(options.paths, key=lambda p: (len(options.paths[p]), p))
                if p in visited]
        shown = [state.current, *near[:self.limits.map_places - 1]]
        lines = [self._place_line(p, state) for p in shown if state.place(p) is not None]
        hidden = len(visited) - len(shown)
        if hidden > 0:
            lines.append(f"({hidden} more visited places farther away are not shown)")
        return "\n".join(lines) or "nothing mapped yet"

    def _place_line(self, place: int, state: MapState) -> str:
        here = state.position(place)
        links = []
        for other in state.neighbours(place):
            there = state.position(other)
            if here is not None and there is not None and math.dist(here, there) > 1e-6:
                links.append(f"{other} ({heading_of(there[0] - here[0], there[1] - here[1]):.0f}°)")
            else:
                links.append(str(other))
        where = f" ({here[0]:.1f}, {here[1]:.1f})" if here is not None else ""
        return f"Place {place}{where}: connected with {', '.join(links) or 'nothing yet'}"

    def _frontier(self, options: Options) -> str:
        fresh = sorted((p for p in options.paths if p in options.unvisited),
                       key=lambda p: (len(options.paths[p]), p))[:self.limits.frontier]
        return ", ".join(f"Place {p} ({_steps(len(options.paths[p]) - 1)})" for p in fresh) or \
            "none"

    def _perception_text(self, context: DecisionContext) -> str:
        lines = []
        for view, candidate in zip(context.perception.views, context.map.candidates,
                                   strict=False):
            lines.append(f"- towards Place {candidate.place}, heading "
                         f"{heading_words(candidate.heading)}: {view.description}")
        return "\n".join(lines) or "nothing"

    def _recall_text(self, context: DecisionContext) -> str:
        here = (context.pose.x, context.pose.y)
        objects = sorted(context.recall.objects, key=lambda o: math.dist(here, o.position)
                         if o.position else (o.distance or 99.0))[:self.limits.objects]
        return "\n".join(f"- {o.describe()}" for o in objects) or "nothing remembered yet"

    def _options_text(self, state: MapState, options: Options) -> str:
        lines = []
        for candidate in state.candidates:
            where = (f" at ({candidate.position[0]:.1f}, {candidate.position[1]:.1f})"
                     if candidate.position else "")
            head = (f"Place {candidate.place} ({candidate.direction.label}, heading "
                    f"{heading_words(candidate.heading)}{where}")
            if candidate.place in options.moves:
                seen = "visited" if candidate.visited else "unvisited"
                lines.append(f"- move to {head}, {seen}, walkable for "
                             f"{candidate.free_distance:.1f} m): commands "
                             f"{[c.value for c in candidate.commands]}")
            else:
                lines.append(f"- (not an option) {head}): blocked, "
                             f"{options.blocked[candidate.place][1]}")
        far = sorted((p for p in options.paths if p in options.unvisited
                      and p not in options.moves and p not in options.blocked),
                     key=lambda p: (len(options.paths[p]), p))[:self.limits.backtracks]
        for place in far:
            path = options.paths[place]
            lines.append(f"- backtrack to Place {place}: {_steps(len(path) - 1)} via "
                         f"{' -> '.join(map(str, path))} (any mapped place may be named)")
        lines.append("- macro: literal motion commands the instruction spells out")
        lines.append("- stop: the instruction is complete")
        return "\n".join(lines)


def _steps(count: int) -> str:
    return f"{count} step" if count == 1 else f"{count} steps"
