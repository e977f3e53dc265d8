"""The offline ``rule`` decision center: a deterministic planner with a model's output shape.

``plan()`` reads the instruction with the rule parser (:mod:`brainnav.language`), grounding
noun phrases the lexicon does not know with the optional grounder. Each step it grounds the
current subgoal in what memory holds (objects seen, with positions on the coordinate map;
:mod:`brainnav.decision.rule_match` picks "the second door on the left", "the table at the far
end"), asks the map for a route over its free-space belief (A*) and moves one place along it;
while the target has not been seen it explores the nearest unvisited place, walking back along
the topological map (backtracking, the map's fewest-steps path to its frontier) when the way
ahead is a dead end. PASS and ALONG (:mod:`brainnav.decision.rule_ways`) go by a thing and on
beyond it, or keep on along the way until a target or the way's end. A move the depth veto stopped
(``DecisionContext.depth_veto``) counts as blocked. Without the coordinate map it falls back to
steering by the bearing of what it sees. Literal motions become steps of the robot's step
length here.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import ClassVar

from brainnav.decision.base import DecisionContext
from brainnav.decision.rule_match import (
    RELATIONS,
    Matcher,
    distance_to,
    remembered_distance,
    same_room,
    view_distance,
)
from brainnav.decision.rule_moves import Moves
from brainnav.decision.rule_semantic import (
    ELSEWHERE_SHARE,
    Prior,
    SemanticPrior,
    combined,
    elsewhere_prior,
    evidence_prior,
    queries,
    rooms_named,
)
from brainnav.decision.rule_tour import bring_forward, choose, group_members
from brainnav.decision.rule_ways import (
    Progress,
    WaySettings,
    pursue_along,
    pursue_pass,
    straight_on,
)
from brainnav.grounding import Grounder
from brainnav.interfaces import Capability
from brainnav.language import parse
from brainnav.language.any_order import describe_order
from brainnav.memory import RememberedObject
from brainnav.types import (
    Action,
    ActionKind,
    Decision,
    Direction,
    MacroAction,
    Pose,
    Subgoal,
    SubgoalKind,
    TargetSpec,
    heading_of,
)

__all__ = ["RELATIONS", "RuleDecisionCenter", "RuleSettings", "motion_steps"]

#: How far from the start the rule brain aims when the words say which side to search (m).
SEARCH_AIM = 6.0


log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class RuleSettings:
    reach_distance: float = 0.75  # an object counts as reached this close (success is 1 m)
    #: ... or this close by a current view's figure, the sighting matched to memory by
    #: position: the perceiver's distance is to the object's nearest point, as the success
    #: test's footprint distance is. 0.9 changed no val outcome with perfect perception and
    #: lost 2.5 points with the sensor model's noisy distances (stops short, or by a door
    #: seen from the far side of its wall), so it is the remembered reach by default; the
    #: cells to stand on are those within reach_distance of the remembered point either way
    #: (within 0.9 of it, judged from 1.0 by the view, the robot stepped off and on a cell
    #: for good: val-path-000)
    footprint_reach: float = 0.75
    settle_distance: float = 1.0  # ... or this close (the success radius) when no way leads nearer
    settle_detour: int = 3  # ... in at most this many steps
    last_step_reach: float = 1.0  # ... or this close at the last step of the budget
    between_tolerance: float = 0.4
    follow_steps: int = 6  # steps spent close behind a person before stopping
    follow_distance: float = 1.2
    near_radius: float = 1.2  # "the table where the flowerpot is": the two within this
    pass_radius: float = 1.2  # an object this close counts as passed
    beyond_steps: int = 2  # steps carried on past a passed object when no distance is said
    along_max_steps: int = 40  # an ALONG with no end in sight gives up after this many moves
    #: how much a frontier gains by what is seen near it, by meaning (rule_semantic): 0, off.
    #: At 1.0 it gave no gain where it was tuned (val 68.3 against 69.2 off) and lost 5 of 80
    #: episodes on a fresh suite (language:20@33000: 41 against 46 successes, all of the loss
    #: in searches that never saw the target), so it is off until it earns its place
    semantic_weight: float = 0.0
    #: how much a frontier gains by a seen thing the words place the target by: its
    #: landmark, a thing in the room named (rule_semantic.evidence_prior)
    evidence_weight: float = 1.0
    #: the share a frontier keeps beside things in another room than the one named
    #: (rule_semantic.elsewhere_prior; 1.0: off)
    elsewhere_share: float = ELSEWHERE_SHARE
    #: the best guess for a target whose relation cannot be confirmed yet is headed for once
    #: the steps left are no more than the steps to it and this many to spare (a stop, and
    #: one for a detour): searching on would end the budget with nothing reached
    guess_margin: int = 2
    #: ... and only in this last share of the budget: with more left, the search has time to
    #: find the one meant (a guess 17 steps off with 19 left, taken, lost the door the next
    #: step would have shown: lang10000-relation-000)
    guess_share: float = 0.5


def motion_steps(subgoal: Subgoal, step_length: float) -> list[tuple[int, MacroAction]]:
    """The subgoal's literal motions as macro actions, each with the index of the motion it
    carries out ("forward 2 m" is four steps of 0.5 m, all of motion 0)."""
    return [(index, action) for index, motion in enumerate(subgoal.motions)
            for action in motion.actions(step_length)]


class RuleDecisionCenter:
    name = "rule"
    # it reads only the perception
    requires: ClassVar[frozenset[Capability]] = frozenset()

    def __init__(self, settings: RuleSettings | None = None,
                 grounder: Grounder | None = None) -> None:
        self.settings = settings or RuleSettings()
        self.grounder = grounder
        self.calls = 0
        self._subgoals: tuple[Subgoal, ...] = ()
        self.plan_warnings: tuple[str, ...] = ()
        self._index = 0
        self._motion_cursor = 0
        #: where the literal motion under way began (for "blocked after 0.5 m of 2 m")
        self._motion_origin: Pose | None = None
        #: why the subgoal under way was cut short (a blocked literal motion), for the thought
        self._cut: str | None = None
        self._followed = 0
        self._progress: Progress | None = None
        #: where the episode began (odometry pose, map place): what "come back" returns to
        self._home: tuple[Pose, int] | None = None
        self._matcher = Matcher(grounder, self.settings.near_radius)
        self._semantic = SemanticPrior(grounder, self.settings.semantic_weight)
        #: (subgoal index, target) -> the object headed for: kept while it fits
        self._committed: dict[tuple[Subgoal | None, TargetSpec], RememberedObject] = {}
        self._tour_note = ""  # the last order said for an any-order group
        #: subgoals whose target is the best guess, the budget running out (rule_match)
        self._guessing: set[Subgoal] = set()
        #: approximations the matcher made, said in the next decision's thought
        self._approximations: list[str] = []
        self._moves = Moves(self._decision, self.settings.reach_distance,
                            self.settings.between_tolerance)
        self._ways = WaySettings(pass_radius=self.settings.pass_radius,
                                 beyond_steps=self.settings.beyond_steps,
                                 along_max_steps=self.settings.along_max_steps)

    # ----------------------------------------------------------------------- step 0
    def plan(self, instruction: str) -> tuple[Subgoal, ...]:
        """The instruction as the rule parser reads it (UsageError naming what it cannot
        ground); the center keeps these subgoals for the episode."""
        parsed = parse(instruction, self.grounder)
        self._subgoals = parsed.subgoals
        #: what was approximated in reading it: said on the terminal and in the log's header
        self.plan_warnings = parsed.warnings
        for warning in parsed.warnings:
            log.warning("instruction: %s", warning)
        self._index = self._motion_cursor = self._followed = 0
        self._progress = self._motion_origin = self._cut = None
        self._home = None
        self._tour_note = ""
        self._approximations = []
        self._matcher.reset()
        self._committed.clear()
        self._guessing.clear()
        self._moves.reset()
        return self._subgoals

    # -------------------------------------------------------------------- each step
    def decide(self, context: DecisionContext) -> Decision:
        self.calls += 1
        if not self._subgoals:
            self.plan(context.instruction)
        if self._home is None:
            self._home = (context.pose, context.map.current)
        notes: list[str] = []
        vetoed = self._moves.note_veto(context)
        if vetoed:
            notes.append(vetoed)
        while self._index < len(self._subgoals):
            subgoal = self._subgoals[self._index]
            if self._progress is None:
                self._progress = Progress(context.pose, context.pose.heading)
            if subgoal.group:
                subgoal = self._order_group(context, notes)
            decision = self._pursue(subgoal, context, notes)
            if decision is not None:
                return decision
            notes.append(self._cut or (f"done, by my best guess: {subgoal.describe()}"
                                       if subgoal in self._guessing
                                       else f"done: {subgoal.describe()}"))
            self._index += 1
            self._motion_cursor = self._followed = 0
            self._progress = self._motion_origin = self._cut = None
        return self._moves.stop(" ".join(notes) + " Every subgoal is done, so I stop.")

    def _plan_text(self) -> tuple[str, ...]:
        return tuple(("[done] " if i < self._index else "[now] " if i == self._index else "")
                     + text for i, text in enumerate(describe_order(self._subgoals)))

    def _order_group(self, context: DecisionContext, notes: list[str]) -> Subgoal:
        """Bring forward the go-to of an any-order group that starts the shortest tour over
        the members whose place is known (rule_tour); the subgoal to pursue now."""
        members = group_members(self._subgoals, self._index)
        known = {}
        for m in members:
            found = self._ground(self._subgoals[m].targets[0], context, self._subgoals[m])
            if found is not None and found.position is not None:
                known[m] = found.position
        here = (context.pose.x, context.pose.y)
        tour = choose(self._index, known, here, lambda m: self._steps_to(known[m], context),
                      context.step_length)
        if tour is not None:
            self._subgoals = bring_forward(self._subgoals, self._index, tour.member)
            said = ", then ".join(self._subgoals[self._index + k].targets[0].describe()
                                  for k in range(len(tour.order)))
            unseen = len(members) - len(known)
            order = said + (f" ({unseen} still to find)" if unseen else "")
            if order != self._tour_note:  # said when the order changes, not every step
                notes.append(f"In any order, the shortest way is: {order} (about "
                             f"{tour.steps:.0f} steps).")
            self._tour_note = order
        return self._subgoals[self._index]

    def _steps_to(self, position: tuple[float, float], context: DecisionContext) -> float:
        """Steps over the map to stand by ``position`` (the straight distance, half as long
        again, when the map knows no way)."""
        state = context.map
        straight = math.dist((context.pose.x, context.pose.y), position) / state.step_length
        if not state.has_coordinates:
            return straight
        here = state.cell_of(context.pose.x, context.pose.y)
        path = state.route(here, self._moves.goal_cells(position, state, False))
        return float(len(path) - 1) if path is not None else 1.5 * straight

    def _decision(self, thought: str, action: Action,
                  commands: tuple[MacroAction, ...]) -> Decision:
        said, self._approximations = " ".join(self._approximations), []
        return Decision(thought=f"{said} {thought.strip()}".strip(), plan=self._plan_text(),
                        action=action, commands=commands,
                        subgoal_index=min(self._index, len(self._subgoals) - 1))

    # -------------------------------------------------------------------- knowledge
    def _ground(self, target: TargetSpec, context: DecisionContext,
                subgoal: Subgoal | None = None) -> RememberedObject | None:
        """The remembered object the words of ``subgoal`` (the current one by default) refer
        to; None if not seen yet. The one headed for before stays the goal while it fits
        (committed: the way to it is re-planned round what blocked it, rather than another
        one taken up)."""
        origin = self._progress.start if self._progress else context.pose
        surfaces = context.map.surface_points() if target.place else ()
        if subgoal is None and self._index < len(self._subgoals):
            subgoal = self._subgoals[self._index]
        # by the subgoal, not its index: an any-order group's members change places
        key = (subgoal, target)
        # a person walks on: the one in sight now is the one to follow, not where one was
        # (kept, two noisy memories of the walker ended two val episodes with the sensor
        # model short of them)
        walking = subgoal is not None and subgoal.kind is SubgoalKind.FOLLOW
        found = self._matcher.ground(target, context.recall.objects, context.pose, origin,
                                     surfaces, keep=None if walking else self._committed.get(key))
        for note in self._matcher.take_notes():  # an approximation: warned, and thought
            log.warning("grounding: %s", note)
            self._approximations.append(f"Note: {note}.")
        if found is not None:
            self._committed[key] = found
        return found

    # ---------------------------------------------------------------------- pursuit
    def _pursue(self, subgoal: Subgoal, context: DecisionContext,
                notes: list[str]) -> Decision | None:
        """A decision for this subgoal, or None when it is already achieved."""
        prefix = " ".join(notes)
        if subgoal.kind is SubgoalKind.MOTIONS:
            return self._next_motion(subgoal, context)
        if subgoal.kind is SubgoalKind.STOP:
            return self._stop_here(prefix)
        if subgoal.kind is SubgoalKind.RETURN and not subgoal.targets:
            return self._return_home(subgoal, context, prefix)
        targets = [self._ground(t, context) for t in subgoal.targets]
        progress = self._progress
        assert progress is not None
        if subgoal.kind is SubgoalKind.ALONG:
            return pursue_along(subgoal, targets[0] if targets else None, progress, context,
                                self._moves, lambda o: self._distance_to(o, context),
                                self._ways, self.settings.reach_distance, prefix)
        if subgoal.kind is SubgoalKind.PASS:
            return pursue_pass(subgoal, targets[0], progress, context, self._moves,
                               lambda o: self._distance_to(o, context), self._ways, prefix)
        if any(t.extreme == "far" for t in subgoal.targets) and not progress.surveyed:
            way = straight_on(self._moves, context, progress.heading)
            if way is not None:  # the farthest one may not be in sight yet
                return self._moves.move(way, context, f"{prefix} I go on to the end of the "
                                        "way first, to see which one is farthest.")
            progress.surveyed = True
            targets = [self._ground(t, context) for t in subgoal.targets]
        if any(t is None for t in targets):
            targets = self._guess_at_deadline(subgoal, targets, context)
        if any(t is None for t in targets):
            missing = [s.describe() for s, t in zip(subgoal.targets, targets, strict=True)
                       if t is None]
            rooms = [h.removeprefix("room:") for h in subgoal.hints if h.startswith("room:")]
            # a perceiver that tells rooms lets the matcher check them; else say it cannot
            told = any(o.room for o in context.recall.objects)
            where = (f" I cannot tell which room is the {' or the '.join(rooms)}, so I search "
                     "wherever it leads." if rooms and not told else "") + self._landmarks_unseen(
                         subgoal, context)
            return self._moves.explore(subgoal, context, f"{prefix} I have not seen the "
                                       f"{' or the '.join(missing)} yet, so I explore.{where}",
                                       self._search_heading(subgoal, progress, context.pose),
                                       self._prior(subgoal, context))
        objects = [t for t in targets if t is not None]
        if subgoal.kind is SubgoalKind.BETWEEN:
            return self._go_between(subgoal, objects, context, prefix)
        target = objects[0]
        distance = self._distance_to(target, context)
        if subgoal.kind is SubgoalKind.FOLLOW:
            return self._follow(subgoal, target, distance, context, prefix)
        if self._reached(target, distance, context):
            return None
        if context.steps_left is not None and context.steps_left <= 1 and \
                distance < self.settings.last_step_reach:
            return None  # a move now would leave no step to stop in: stop within the radius
        if target.position is not None and \
                self._own_distance(target, context) <= self.settings.settle_distance and \
                not self._moves.can_get_closer(target.position, context,
                                               within=self.settings.settle_detour,
                                               target=target):
            # as close as a short way allows, and within the success radius: a detour of
            # many steps for the last few centimetres ran the lab's "go to the trash can"
            # round the room and out of its budget, 0.9 m from the can
            return None
        return self._moves.approach(target.position, target, context,
                                    f"{prefix} I see the {subgoal.targets[0].describe()} "
                                    f"about {distance:.1f} m away and head for it.", subgoal)

    def _guess_at_deadline(self, subgoal: Subgoal, targets: list[RememberedObject | None],
                           context: DecisionContext) -> list[RememberedObject | None]:
        """The last subgoal's target as the best guess (Matcher.best_guess) once the steps
        left come down to those to it and guess_margin: "the plant in the corner" with no
        wall by the one plant seen, the budget ending. Said when it starts, and at the stop;
        ``targets`` unchanged otherwise."""
        later = self._subgoals[self._index + 1:]
        if subgoal.kind is not SubgoalKind.REACH or len(subgoal.targets) != 1 or \
                context.steps_left is None or any(s.kind is not SubgoalKind.STOP
                                                  for s in later):
            return targets
        assert self._progress is not None
        spec = subgoal.targets[0]
        guess = self._matcher.best_guess(spec, context.recall.objects, context.pose,
                                         self._progress.start)
        if guess is None or guess.position is None:
            return targets
        if subgoal not in self._guessing:
            steps = self._steps_to(guess.position, context)
            budget = context.step + context.steps_left
            if context.steps_left > steps + self.settings.guess_margin or \
                    context.steps_left > math.ceil(self.settings.guess_share * budget):
                return targets
            self._guessing.add(subgoal)
            note = (f"{context.steps_left} steps are left and I cannot yet confirm the "
                    f"{spec.describe()}, so I head for my best guess: the {guess.words}")
            log.warning("grounding: %s", note)
            self._approximations.append(f"Note: {note}.")
        return [guess]

    def _landmarks_unseen(self, subgoal: Subgoal, context: DecisionContext) -> str:
        """ "Nor any sofa": landmarks not seen yet, which the search looks for as well (the
        target is only known once both are)."""
        kinds = {k for t in subgoal.targets for k in (t.near, t.near_also)
                 if k and not self._matcher.landmarks(k, context.recall.objects)}
        # "between the two chairs": one chair seen is not yet two
        pairs = {t.near for t in subgoal.targets if t.near and t.near == t.near_also
                 and len(self._matcher.landmarks(t.near, context.recall.objects)) == 1}
        return (f" Nor any {' or '.join(sorted(k.replace('_', ' ') for k in kinds))}: I look "
                "for both." if kinds else "") + "".join(
            f" I have seen one {k.replace('_', ' ')} of the two: I look for the other."
            for k in sorted(pairs))

    def _prior(self, subgoal: Subgoal, context: DecisionContext) -> Prior | None:
        """How much more a frontier is worth for what was seen near it, by meaning: the
        subgoal's targets and room, and the next subgoal's targets (looked for on the way)."""
        following = self._subgoals[self._index + 1:]
        objects = context.recall.objects
        meaning = self._semantic.prior(queries(subgoal, following), objects)
        return combined(meaning, evidence_prior(self._anchors(subgoal, context),
                                                self.settings.evidence_weight),
                        elsewhere_prior(objects, rooms_named(subgoal),
                                        self.settings.elsewhere_share))

    def _anchors(self, subgoal: Subgoal, context: DecisionContext
                 ) -> list[tuple[tuple[float, float], float]]:
        """Seen things the words place a target not yet found by, with their share: the
        landmarks of "in front of the plant" or "between the cabinet and the door" (not of
        "farthest from"), things the perceiver said stand in the room named, and, at half
        share, things of the target's kind whose landmark is not seen yet."""
        objects = context.recall.objects
        anchors: list[tuple[tuple[float, float], float]] = []
        for target in subgoal.targets:
            if target.near and target.near_how != "farthest":
                marks = [*self._matcher.landmarks(target.near, objects),
                         *self._matcher.landmarks(target.near_also, objects)]
                anchors += [(p, 1.0) for p in marks]
                if not marks:
                    anchors += [(o.position, 0.5) for o in objects if o.position is not None
                                and o.credible and o.category == target.category]
            if target.place and target.place.startswith("room:"):
                room = target.place.removeprefix("room:")
                anchors += [(o.position, 1.0) for o in objects if o.position is not None
                            and o.credible and same_room(o.room, room)]
        return anchors

    def _search_heading(self, subgoal: Subgoal, progress: Progress, here: Pose) -> float | None:
        """Where to look first for a target not yet seen: straight on for "the second door"
        (counted along the way); towards the side the relation names, as seen from where the
        subgoal began ("the bin behind you", "the chair on the left front side"): the heading
        from here to a point SEARCH_AIM metres that way from the start, so moves on a
        four-way lattice zig-zag along a diagonal; to the side a turn word names ("turn left
        and find ..."); else None (the frontiers' gain alone)."""
        target = subgoal.targets[0] if subgoal.targets else None
        if target is None:
            return None
        if target.ordinal:
            return progress.start.heading
        if target.relation not in RELATIONS:
            # "turn left and find the chair": to that side of the way the subgoal began
            turn = -90.0 if "turn_left" in subgoal.hints else 90.0 if "turn_right" in \
                subgoal.hints else None
            return None if turn is None else progress.start.heading + turn
        low, high = RELATIONS[target.relation]
        aim = progress.start.moved(SEARCH_AIM, (low + high) / 2)
        if math.dist((here.x, here.y), (aim.x, aim.y)) < 1.0:
            return aim.heading
        return heading_of(aim.x - here.x, aim.y - here.y)

    def _stop_here(self, prefix: str) -> Decision | None:
        if self._index < len(self._subgoals) - 1:
            return None  # "wait there, then ...": a pause, and the next subgoal goes on
        self._index = len(self._subgoals)
        return self._moves.stop(f"{prefix} The instruction says to stop here.")

    def _return_home(self, subgoal: Subgoal, context: DecisionContext,
                     prefix: str) -> Decision | None:
        """Back to where the episode began: the paper's backtracking, one BACKTRACK along the
        topological map's fewest-steps path to the start place (absolute orientation), or a
        route over the coordinate map when the topology has none; None once there."""
        assert self._home is not None
        start, place = self._home
        gap = math.dist((context.pose.x, context.pose.y), (start.x, start.y))
        if gap <= max(self.settings.between_tolerance, context.step_length * 0.75):
            return None
        state = context.map
        path = state.shortest_path(state.current, place) if state.has_topology else None
        if path is not None and len(path) >= 2:
            self._moves.last = None
            return self._decision(f"{prefix} The start is {gap:.1f} m away; I backtrack over "
                                  f"the map to place {place} ({len(path) - 1} steps).",
                                  Action(ActionKind.BACKTRACK, place, path), ())
        return self._moves.approach((start.x, start.y), None, context, f"{prefix} The start "
                                    f"is {gap:.1f} m away; I head back to it.", subgoal,
                                    exact=True)

    def _reached(self, target: RememberedObject, distance: float,
                 context: DecisionContext) -> bool:
        """Within reach as the success test judges it: a current view's footprint distance
        within footprint_reach, or the remembered position within reach_distance."""
        seen = view_distance(target, context, strict=True)
        if seen is not None and seen <= self.settings.footprint_reach:
            return True
        return distance <= self.settings.reach_distance

    def _distance_to(self, target: RememberedObject, context: DecisionContext) -> float:
        return distance_to(target, context)

    @staticmethod
    def _own_distance(target: RememberedObject, context: DecisionContext) -> float:
        """Metres to this very thing: a view's figure only for the sighting matched to it by
        position (a look-alike in view elsewhere is not it), else its remembered place."""
        seen = view_distance(target, context, strict=True)
        if seen is not None or target.position is None:
            return seen if seen is not None else math.inf
        return remembered_distance(target, (context.pose.x, context.pose.y), context.map)

    def _next_motion(self, subgoal: Subgoal, context: DecisionContext) -> Decision | None:
        # distances said in metres become steps of this robot's step length; a literal
        # motion is no route choice, so a veto of it is not remembered as a way
        self._moves.last = None
        steps = motion_steps(subgoal, context.step_length)
        commands = tuple(action for _, action in steps)
        if self._motion_cursor and self._blocked(commands, context):
            self._cut = self._blocked_note(subgoal, steps, context)
            log.warning("literal motion: %s", self._cut)
            return None
        if self._motion_cursor >= len(commands):
            return None
        if self._motion_cursor == 0 or steps[self._motion_cursor - 1][0] != \
                steps[self._motion_cursor][0]:
            self._motion_origin = context.pose  # a new motion of the instruction begins
        command = commands[self._motion_cursor]
        self._motion_cursor += 1
        if command is MacroAction.STOP:
            self._index = len(self._subgoals)  # a spoken "stop" ends the instruction
            return self._moves.stop(f"The instruction says to stop now (command "
                                    f"{self._motion_cursor} of {len(commands)}).")
        return self._decision(
            f"Command {self._motion_cursor} of {len(commands)}: "
            f"{command.value.replace('_', ' ')}.", Action(ActionKind.MACRO), (command,))

    def _blocked(self, commands: tuple[MacroAction, ...], context: DecisionContext) -> bool:
        """Whether the straight move just made was stopped (a collision or the depth veto):
        pushing on into the same wall would only hit it again."""
        last = commands[self._motion_cursor - 1]
        return bool(last.translation) and (context.last_collided or
                                           context.depth_veto is not None)

    def _blocked_note(self, subgoal: Subgoal, steps: list[tuple[int, MacroAction]],
                      context: DecisionContext) -> str:
        """ "'forward 2 m' was blocked after 0.5 m; I leave out the rest (stop)"."""
        index = steps[self._motion_cursor - 1][0]
        motion = subgoal.motions[index]
        origin = self._motion_origin or context.pose
        got = math.dist((context.pose.x, context.pose.y), (origin.x, origin.y))
        rest = [m.describe() for m in subgoal.motions[index + 1:]
                if m.action is not MacroAction.STOP]
        left = f"; I leave out the rest ({', '.join(rest)})" if rest else ""
        return (f"'{motion.describe()}' was blocked after {got:.1f} m (command "
                f"{index + 1} of {len(subgoal.motions)}), so I stop pushing{left}.")

    def _go_between(self, subgoal: Subgoal, objects: list[RememberedObject],
                    context: DecisionContext, prefix: str) -> Decision | None:
        a, b = objects
        if a.position is None or b.position is None:
            return self._moves.steer(context, a.heading, f"{prefix} I steer towards the "
                                     f"{subgoal.targets[0].describe()}.")
        middle = ((a.position[0] + b.position[0]) / 2, (a.position[1] + b.position[1]) / 2)
        gap = math.dist((context.pose.x, context.pose.y), middle)
        if gap <= max(self.settings.between_tolerance, context.step_length * 0.75):
            return None
        return self._moves.approach(middle, None, context, f"{prefix} The middle between the "
                                    f"{subgoal.targets[0].describe()} and the "
                                    f"{subgoal.targets[1].describe()} is {gap:.1f} m away.",
                                    subgoal, exact=True)

    def _follow(self, subgoal: Subgoal, person: RememberedObject, distance: float,
                context: DecisionContext, prefix: str) -> Decision | None:
        """Keep close behind the person for a while, then stop next to them."""
        if distance <= self.settings.follow_distance:
            self._followed += 1
        progress = f"({self._followed}/{self.settings.follow_steps} steps followed)"
        # stop beside them only while they are in view: where memory last saw a walking
        # person is not where they are
        if self._followed >= self.settings.follow_steps and distance <= 1.0 and \
                self._in_view(person, context):
            return None
        if context.steps_left is not None and context.steps_left <= 1 and \
                distance <= self.settings.last_step_reach and self._in_view(person, context):
            return None  # the budget's last step: stop beside them, followed or not
        if distance <= self.settings.reach_distance:
            # a turn to face them that collided is not tried again from here: the robot
            # stood by a wall turning into it for four steps (gen50000-interaction-000)
            turn = None if context.last_collided else self._face(person, context)
            return self._decision(
                f"{prefix} I am {distance:.1f} m from the person {progress}; I hold still and "
                "let them lead.", Action(ActionKind.MACRO), (turn,) if turn else
                (MacroAction.STOP,))
        return self._moves.approach(person.position, person, context,
                                    f"{prefix} The person is {distance:.1f} m away "
                                    f"{progress}; I follow.", subgoal)

    @staticmethod
    def _in_view(target: RememberedObject, context: DecisionContext) -> bool:
        """Whether one of the current views shows the remembered thing."""
        return any((obj.category, obj.colour, obj.name) == (target.category, target.colour,
                                                            target.name)
                   for view in context.perception.views for obj in view.objects)

    def _face(self, person: RememberedObject, context: DecisionContext) -> MacroAction | None:
        """A turn that brings the person in front, if they are not already."""
        turns = Direction.towards(person.heading - context.pose.heading).turns
        return turns[0] if turns else None
