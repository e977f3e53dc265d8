"""The robot interface: capture four views and the pose, execute a macro action, stop."""

from __future__ import annotations

import logging
from abc import ABC, abstractmethod
from typing import Any

from brainnav.types import MacroAction, MotionResult, Observation, Pose

log = logging.getLogger(__name__)


class Robot(ABC):
    """A body the agent drives. Use as a context manager: leaving it stops the robot."""

    #: Short name for logs ("sim", "limo", "ros2").
    name: str = "robot"
    #: Metres of one forward / backward macro action.
    step_length: float = 0.5

    @abstractmethod
    def capture(self) -> Observation:
        """Take the four views (front, right, back, left) and read the odometry pose."""

    @abstractmethod
    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        """Carry out one macro action; ``distance`` overrides the step length of a move."""

    @abstractmethod
    def stop(self) -> None:
        """Command zero velocity now. Must be safe to call at any time, repeatedly."""

    def close(self) -> None:  # noqa: B027  (robots without resources need nothing here)
        """Release the hardware or simulator."""

    def ground_truth(self) -> Pose | None:
        """The true pose in the scene frame, where known (the simulator); never for the agent."""
        return None

    def ground_truth_objects(self) -> dict[str, tuple[float, float]]:
        """True positions of things that move (walking persons), where known."""
        return {}

    def environment_signature(self) -> str:
        """Identifies the environment, so remembered experience is only reused in the same one."""
        return self.name

    def __enter__(self) -> Robot:
        return self

    def __exit__(self, *exc: Any) -> None:
        try:
            self.stop()
        except Exception:  # stopping must never mask the error that got us here
            log.exception("could not stop the robot")
        finally:
            self.close()
