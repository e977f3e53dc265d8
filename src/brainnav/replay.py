"""Experience reuse for the loop: look a stored trajectory up (step 1), walk it with absolute
orientation and no reasoning, and store this episode's trajectory when it ended well."""

from __future__ import annotations

from dataclasses import dataclass

from brainnav.interfaces import Robot
from brainnav.mapping import DualMap, MapState
from brainnav.memory import ExperienceStore, Memory
from brainnav.memory.experience import Experience
from brainnav.motion import MotionReport, MotionUnit
from brainnav.types import Perception, Pose


@dataclass
class Walk:
    """How walking a stored trajectory went."""

    state: MapState  # the map when the walk began (the step's record holds it)
    report: MotionReport
    arrived: bool


class ExperienceReplay:
    """Reuses and stores trajectories through an :class:`ExperienceStore`."""

    def __init__(self, store: ExperienceStore, robot: Robot, spatial_map: DualMap,
                 memory: Memory, motion: MotionUnit) -> None:
        self.store = store
        self.robot = robot
        self.map = spatial_map
        self.memory = memory
        self.motion = motion

    def lookup(self, instruction: str, start: Pose | None) -> Experience | None:
        return self.store.lookup(instruction, self.robot.environment_signature(), start,
                                 self.robot.step_length)

    def walk(self, experience: Experience, step: int, pose: Pose) -> Walk:
        """Follow the stored places from where the robot stands (it must be the first one);
        the places walked become visited places of the map and of memory."""
        path = [self.map.place_for_cell(cell) for cell in experience.cells]
        state = self.map.state()
        report = MotionReport()
        arrived = path[0] == state.current and self.motion.follow_path(
            path, state, report, final_heading=experience.final_heading)
        for origin, target, ok in report.legs:
            self.map.record_move(origin, target, ok)
            self.memory.observe(step, target if ok else origin, pose, Perception(()))
        self.memory.record(step, state.current, report.actions, report.collided)
        return Walk(state, report, arrived)

    def used(self, experience: Experience) -> None:
        self.store.mark_used(experience)

    def keep(self, instruction: str, start: Pose | None, final_heading: float) -> int | None:
        """Store the loop-free path of places this episode walked; returns how many places,
        or None when there is nothing to store (no coordinate map, a place off the grid)."""
        cells = [self.map.coordinates.cell(p) for p in self.memory.trajectory]
        on_grid = [c for c in cells if c is not None]
        if not self.map.use_coordinates or len(on_grid) < len(cells):
            return None
        # drop detours: the replay walks the loop-free version of the path
        loop_free: list[tuple[int, int]] = []
        for cell in on_grid:
            if cell in loop_free:
                del loop_free[loop_free.index(cell) + 1:]
            else:
                loop_free.append(cell)
        self.store.store(instruction, self.robot.environment_signature(), start,
                         self.robot.step_length, loop_free, final_heading)
        return len(loop_free)
