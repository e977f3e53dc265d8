"""The closed loop: the paper's steps 0-9 wiring the five modules, and nothing else.

    step 0  DecisionCenter.plan(instruction)          -> subgoals
    step 1  ExperienceStore.lookup(...)                -> replay through the motion unit, or not
    loop:   Robot.capture -> Perceiver.perceive -> DualMap.update -> Memory.recall
            -> DecisionCenter.decide -> MotionUnit.execute -> DualMap / Memory / EpisodeLog
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

from brainnav.decision.base import DecisionCenter, DecisionContext
from brainnav.errors import BrainNavError
from brainnav.goals import Goal, Outcome, judge
from brainnav.mapping import DualMap, MapState
from brainnav.memory import ExperienceStore, Memory
from brainnav.motion import MotionReport, MotionUnit
from brainnav.perception import Perceiver
from brainnav.report.log import EpisodeLog, to_jsonable
from brainnav.robots.base import Robot
from brainnav.types import ActionKind, Decision, MacroAction, Observation, Perception, Pose, Subgoal

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class EpisodeSummary:
    run_dir: str
    instruction: str
    steps: int
    path_length: float  # metres actually travelled
    stopped: bool  # the decision centre chose to stop (not the step budget)
    reason: str  # stopped | step budget | interrupted | error: ...
    reused_experience: bool
    decision_calls: int
    collisions: int
    success: bool | None  # None when no goal is known
    navigation_error: float | None
    reached: tuple[bool, ...] = ()
    subgoals: tuple[str, ...] = ()
    model_calls: int = 0  # logical model calls (each step record lists its own)
    prompt_tokens: int = 0
    completion_tokens: int = 0
    model_cost_usd: float = 0.0  # 0 when no price is configured for the model

    def to_dict(self) -> dict[str, Any]:
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["reached"] = list(self.reached)
        data["subgoals"] = list(self.subgoals)
        return data


@dataclass
class _Trace:
    """What the episode did, kept for the summary (every figure is also in the log)."""

    true_positions: list[tuple[float, float]] = field(default_factory=list)
    odometry_positions: list[tuple[float, float]] = field(default_factory=list)
    dynamic: list[dict[str, tuple[float, float]]] = field(default_factory=list)
    actions: list[str] = field(default_factory=list)
    collisions: int = 0
    length: float = 0.0  # metres actually travelled (ground truth from the robot)
    model: dict[str, float] = field(default_factory=lambda: dict.fromkeys(
        ("calls", "prompt_tokens", "completion_tokens", "cost_usd"), 0.0))


StepCallback = Callable[[int, Decision | None, MotionReport, Pose], None]


class Agent:
    def __init__(self, robot: Robot, perceiver: Perceiver, spatial_map: DualMap, memory: Memory,
                 decision: DecisionCenter, motion: MotionUnit, episode_log: EpisodeLog, *,
                 experience: ExperienceStore | None = None, goals: tuple[Goal, ...] = (),
                 max_steps: int = 25, header: dict[str, Any] | None = None,
                 forget_map: bool = False, on_step: StepCallback | None = None) -> None:
        self.robot = robot
        self.perceiver = perceiver
        self.map = spatial_map
        self.memory = memory
        self.decision = decision
        self.motion = motion
        self.log = episode_log
        self.experience = experience
        self.goals = goals
        self.max_steps = max_steps
        self.header = header or {}
        self.forget_map = forget_map
        self.on_step = on_step
        self._trace = _Trace()
        self._step = 0
        self._true_before: Pose | None = None  # ground truth when the current step sensed
        self._last_odometry = Pose(0.0, 0.0, 0.0)

    # ------------------------------------------------------------------------ episode
    def run(self, instruction: str,
            subgoals: tuple[Subgoal, ...] | None = None) -> EpisodeSummary:
        # step 0, unless composition planned before opening the robot (raises UsageError)
        subgoals = subgoals if subgoals is not None else self.decision.plan(instruction)
        start_true = self.robot.ground_truth()
        self.log.header(instruction=instruction, robot=self.robot.name,
                        subgoals=[s.describe() for s in subgoals],
                        goals=[g.to_dict() for g in self.goals],
                        start_true_pose=start_true.to_dict() if start_true else None,
                        **self.header)
        self._note_position(start_true, Pose(0.0, 0.0, 0.0))
        stopped, reused, reason = False, False, "step budget"
        try:
            experience = self._lookup(instruction, start_true)
            if experience is not None:
                reused, stopped = self._replay(experience)
            while not stopped and self._step < self.max_steps:
                stopped = self._loop_step(instruction, subgoals)
            reason = "stopped" if stopped else reason
        except KeyboardInterrupt:
            reason = "interrupted"
            self.log.event(self._step, "interrupted", "Ctrl-C: the robot was told to stop")
            raise
        except Exception as error:
            reason = f"error: {error}"
            kind = "error" if isinstance(error, BrainNavError) else "crash"
            self.log.event(self._step, kind, f"{type(error).__name__}: {error}")
            raise
        finally:
            self._safe_stop()
            self._log_unrecorded_calls()
            summary = self._summarise(instruction, subgoals, stopped, reason, reused)
            self.log.write("summary", **summary.to_dict())
            if summary.success or (summary.success is None and stopped):
                self._store(instruction, start_true, reused)
        return summary

    def _safe_stop(self) -> None:
        try:
            self.robot.stop()
        except Exception as error:  # the summary must still be written
            log.error("could not stop the robot: %s", error)
            self.log.event(self._step, "error", f"could not stop the robot: {error}")

    # ------------------------------------------------------------------------- a step
    def _sense(self) -> tuple[Observation, Perception, MapState]:
        observation = self.robot.capture()
        self._true_before = self.robot.ground_truth()
        perception = self.perceiver.perceive(observation)
        if self.forget_map:
            self.map.forget()
        state = self.map.update(observation.pose, perception)
        self.memory.observe(self._step, state.current, observation.pose, perception)
        return observation, perception, state

    def _loop_step(self, instruction: str, subgoals: tuple) -> bool:
        begin = time.perf_counter()
        observation, perception, state = self._sense()
        sensed = time.perf_counter()
        recall = self.memory.recall(state.current)
        context = DecisionContext(
            step=self._step, instruction=instruction, pose=observation.pose,
            perception=perception, map=state, recall=recall,
            steps_left=self.max_steps - self._step, step_length=self.robot.step_length,
            last_collided=bool(self.memory.history and self.memory.history[-1].collided),
            observation=observation)
        decision = self.decision.decide(context)
        decided = time.perf_counter()
        report = self.motion.execute(decision, state)
        for origin, target, arrived in report.legs:
            self.map.record_move(origin, target, arrived)
        self.memory.record(self._step, state.current, report.actions, report.collided)
        moved = time.perf_counter()
        self._record_step(observation, perception, state, recall.text, decision, report,
                          timings={"sense": sensed - begin, "decide": decided - sensed,
                                   "motion": moved - decided})
        return decision.action.kind is ActionKind.STOP

    def _note_position(self, true_pose: Pose | None, odometry: Pose | None = None) -> None:
        trace = self._trace
        if true_pose is not None:
            trace.true_positions.append((true_pose.x, true_pose.y))
        if odometry is not None:
            trace.odometry_positions.append((odometry.x, odometry.y))
        trace.dynamic.append(dict(self.robot.ground_truth_objects()))

    def _record_step(self, observation: Observation, perception: Perception, state: MapState,
                     recall: str, decision: Decision | None, report: MotionReport,
                     timings: dict[str, float], reused: bool = False) -> None:
        images = {v.direction.label: self.log.save_image(self._step, v.direction.label, v.rgb)
                  for v in observation.views}
        motion = []
        for result in report.results:
            self._trace.actions.append(result.action.value)
            self._trace.collisions += int(result.collided)
            self._trace.length += result.distance_moved
            motion.append(_plain(result))
            self._note_position(result.true_pose, result.pose)
        if report.results:
            self._last_odometry = report.results[-1].pose
        self.log.write(
            "step", step=self._step, time=observation.time, place=state.current,
            pose=observation.pose.to_dict(),
            true_pose=self._true_before.to_dict() if self._true_before else None,
            images=images, perception=[_plain(v) for v in perception.views],
            map=state, recall=recall,
            decision=_plain(decision) if decision else None, motion=motion,
            motion_note=report.note, reused_experience=reused,
            dynamic=self.robot.ground_truth_objects(), timings=timings,
            model_calls=self._model_calls())
        if self.on_step is not None:
            self.on_step(self._step, decision, report, observation.pose)
        self._step += 1

    def _model_calls(self) -> list[dict[str, Any]]:
        """Call records (tokens, latency, cost) of model-backed modules since the last step."""
        calls: list[dict[str, Any]] = []
        # a wrapper (the hallucination noise) keeps the model-backed perceiver as ``inner``
        inner = getattr(self.perceiver, "inner", None)
        for component in (self.perceiver, inner, self.decision):
            drain = getattr(component, "drain_calls", None)
            if drain is not None:
                calls.extend(drain())
        totals = self._trace.model
        for call in calls:
            totals["calls"] += 1
            totals["prompt_tokens"] += call.get("prompt_tokens") or 0
            totals["completion_tokens"] += call.get("completion_tokens") or 0
            totals["cost_usd"] += call.get("cost_usd") or 0.0
        return calls

    def _log_unrecorded_calls(self) -> None:
        """Calls of a step that failed before its record was written still count."""
        for call in self._model_calls():
            self.log.event(self._step, "model", f"{call.get('purpose')}: "
                           f"{call.get('error') or 'answered'} ({call.get('requests')} requests, "
                           f"{call.get('prompt_tokens')}+{call.get('completion_tokens')} tokens)")

    # -------------------------------------------------------------- experience reuse
    def _lookup(self, instruction: str, start: Pose | None) -> Any:
        if self.experience is None or not self.memory.enabled:
            return None
        return self.experience.lookup(instruction, self.robot.environment_signature(), start,
                                      self.robot.step_length)

    def _replay(self, experience: Any) -> tuple[bool, bool]:
        """Walk a stored trajectory with absolute orientation, with no decision calls.

        Returns (reused, stopped). A blocked replay hands over to normal reasoning, and does
        not count as reuse."""
        self.log.event(self._step, "replay", f"reusing experience {experience.id}: "
                       f"{len(experience.cells) - 1} moves, no reasoning")
        observation, perception, state = self._sense()
        path = [self.map.place_for_cell(cell) for cell in experience.cells]
        state = self.map.state()
        report = MotionReport()
        arrived = path[0] == state.current and self.motion.follow_path(
            path, state, report, final_heading=experience.final_heading)
        for origin, target, ok in report.legs:
            self.map.record_move(origin, target, ok)
            self.memory.observe(self._step, target if ok else origin, observation.pose,
                                Perception(()))
        self.memory.record(self._step, state.current, report.actions, report.collided)
        self._record_step(observation, perception, state, "replaying a stored experience",
                          None, report, timings={}, reused=True)
        if not arrived:
            self.log.event(self._step, "replay", "the stored path is blocked or does not start "
                           f"here ({report.note or 'different start place'}); reasoning instead")
            return False, False
        if self.experience is not None:
            self.experience.mark_used(experience)
        # sense once at the end so the maps hold the goal place, then stop
        observation, perception, state = self._sense()
        stop = MotionReport(results=[self.robot.execute(MacroAction.STOP)])
        self._record_step(observation, perception, state, "experience replayed", None, stop,
                          timings={}, reused=True)
        return True, True

    def _store(self, instruction: str, start: Pose | None, reused: bool) -> None:
        if self.experience is None or not self.memory.enabled or reused:
            return
        cells = [self.map.coordinates.cell(p) for p in self.memory.trajectory]
        if not self.map.use_coordinates or any(c is None for c in cells):
            return
        # drop detours: the replay walks the loop-free version of the path
        loop_free: list[tuple[int, int]] = []
        for cell in cells:
            if cell in loop_free:
                del loop_free[loop_free.index(cell) + 1:]
            else:
                loop_free.append(cell)  # type: ignore[arg-type]
        self.experience.store(instruction, self.robot.environment_signature(), start,
                              self.robot.step_length, loop_free, self._last_odometry.heading)
        self.log.event(self._step, "memory", f"stored the trajectory ({len(loop_free)} places)")

    # --------------------------------------------------------------------- summary
    def _summarise(self, instruction: str, subgoals: tuple, stopped: bool, reason: str,
                   reused: bool) -> EpisodeSummary:
        trace = self._trace
        outcome: Outcome | None = None
        if self.goals and trace.true_positions:
            outcome = judge(self.goals, trace.true_positions, stopped,
                            trace.actions, trace.dynamic)
        return EpisodeSummary(
            run_dir=str(self.log.run_dir), instruction=instruction, steps=self._step,
            path_length=round(trace.length, 3), stopped=stopped, reason=reason,
            reused_experience=reused, decision_calls=self.decision.calls,
            collisions=trace.collisions,
            success=outcome.success if outcome else None,
            navigation_error=round(outcome.navigation_error, 3) if outcome else None,
            reached=outcome.reached if outcome else (),
            subgoals=tuple(s.describe() for s in subgoals),
            model_calls=int(trace.model["calls"]),
            prompt_tokens=int(trace.model["prompt_tokens"]),
            completion_tokens=int(trace.model["completion_tokens"]),
            model_cost_usd=round(trace.model["cost_usd"], 6))


def _plain(value: Any) -> Any:
    return to_jsonable(value)
