"""Value types passed between modules: poses, views, observations, macro actions.

Headings follow the paper's code: degrees, 0 = the robot's initial facing (+y, "north"),
clockwise positive, so 90 = +x ("east"), 180 = -y, 270 = -x. A heading h points along
(sin h, cos h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum, IntEnum

import numpy as np


def normalize_heading(degrees: float) -> float:
    """Wrap a heading into [0, 360)."""
    wrapped = math.fmod(degrees, 360.0)
    if wrapped < 0:
        wrapped += 360.0
    # fmod of a tiny negative number can round to exactly 360
    return 0.0 if wrapped >= 360.0 else wrapped


def heading_difference(target: float, current: float) -> float:
    """Signed smallest turn from ``current`` to ``target`` in degrees, in (-180, 180]."""
    diff = normalize_heading(target - current)
    return diff - 360.0 if diff > 180.0 else diff


def heading_vector(degrees: float) -> tuple[float, float]:
    """Unit vector (dx, dy) a heading points along."""
    rad = math.radians(degrees)
    return math.sin(rad), math.cos(rad)


def heading_of(dx: float, dy: float) -> float:
    """Heading (degrees, clockwise from +y) of the direction (dx, dy)."""
    return normalize_heading(math.degrees(math.atan2(dx, dy)))


@dataclass(frozen=True, slots=True)
class Pose:
    """A planar pose: position in metres and absolute heading in degrees (see module doc)."""

    x: float
    y: float
    heading: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "heading", normalize_heading(self.heading))

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def distance_to(self, other: Pose | tuple[float, float]) -> float:
        ox, oy = (other.x, other.y) if isinstance(other, Pose) else other
        return math.hypot(ox - self.x, oy - self.y)

    def moved(self, distance: float, turn: float = 0.0) -> Pose:
        """The pose after turning by ``turn`` degrees (clockwise) then moving ``distance``."""
        heading = normalize_heading(self.heading + turn)
        dx, dy = heading_vector(heading)
        return Pose(self.x + distance * dx, self.y + distance * dy, heading)

    def bearing_to(self, x: float, y: float) -> float:
        """Bearing of a point relative to this pose's facing, degrees in (-180, 180]."""
        return heading_difference(heading_of(x - self.x, y - self.y), self.heading)

    def relative_to(self, origin: Pose) -> Pose:
        """This pose expressed in the frame of ``origin`` (origin at (0, 0), facing 0)."""
        fx, fy = heading_vector(origin.heading)
        dx, dy = self.x - origin.x, self.y - origin.y
        return Pose(dx * fy - dy * fx, dx * fx + dy * fy, self.heading - origin.heading)

    def in_world(self, origin: Pose) -> Pose:
        """Inverse of :meth:`relative_to`: a pose given in ``origin``'s frame, in the world."""
        fx, fy = heading_vector(origin.heading)
        return Pose(origin.x + self.x * fy + self.y * fx, origin.y - self.x * fx + self.y * fy,
                    self.heading + origin.heading)

    def to_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "heading": self.heading}


class Direction(IntEnum):
    """The four views, in the paper's order (the robot turns clockwise to take them)."""

    FRONT = 0
    RIGHT = 1
    BACK = 2
    LEFT = 3

    @property
    def offset(self) -> float:
        """Heading offset of this view from the robot's facing, in degrees."""
        return 90.0 * int(self)

    @property
    def label(self) -> str:
        return self.name.lower()


class MacroAction(Enum):
    """The paper's macro actions. ``value`` is the name used in logs, prompts and the CLI."""

    FORWARD = "forward"
    TURN_LEFT = "turn_left"
    TURN_RIGHT = "turn_right"
    TURN_AROUND = "turn_around"
    BACKWARD = "backward"
    STOP = "stop"

    @property
    def turn(self) -> float:
        """Clockwise turn in degrees this action makes before any translation."""
        return _TURNS.get(self, 0.0)

    @property
    def translation(self) -> int:
        """+1 forward, -1 backward, 0 none, in units of the step length."""
        return {MacroAction.FORWARD: 1, MacroAction.BACKWARD: -1}.get(self, 0)

    @classmethod
    def parse(cls, text: str) -> MacroAction:
        key = text.strip().lower().replace("-", "_").replace(" ", "_")
        for action in cls:
            if key in (action.value, action.name.lower()):
                return action
        raise ValueError(f"unknown macro action {text!r}; one of {[a.value for a in cls]}")


_TURNS = {
    MacroAction.TURN_LEFT: -90.0,
    MacroAction.TURN_RIGHT: 90.0,
    MacroAction.TURN_AROUND: 180.0,
}

#: Index of each action in the Gymnasium action space.
ACTIONS: tuple[MacroAction, ...] = tuple(MacroAction)


@dataclass(frozen=True, slots=True)
class ObjectSighting:
    """Ground truth about one object seen in a view."""

    object_id: str
    category: str
    colour: str | None
    name: str | None
    distance: float  # metres from the camera to the nearest point of the object's footprint
    bearing: float  # degrees, relative to the view's centre, clockwise positive
    visible_fraction: float  # share of the object's sample points in the frustum and unoccluded


@dataclass(frozen=True, eq=False)
class View:
    """One camera view. ``depth`` (metres) and ``segmentation`` are present when requested."""

    direction: Direction
    heading: float  # absolute heading the camera looked along, odometry frame
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None = None  # (H, W) float32 metres
    segmentation: np.ndarray | None = None  # (H, W) int32 instance index, -1 = none
    objects: tuple[ObjectSighting, ...] = ()
    free_distance: float = math.inf  # metres the robot's footprint can travel along the view


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot senses at one step: four views and the odometry pose."""

    views: tuple[View, ...]
    pose: Pose  # odometry, frame anchored at the start pose
    time: float = 0.0  # seconds since the episode began
    instance_names: tuple[str, ...] = field(default=())  # segmentation index -> object id

    def view(self, direction: Direction) -> View:
        return self.views[int(direction)]


@dataclass(frozen=True, slots=True)
class MotionResult:
    """What executing one macro action did."""

    action: MacroAction
    pose: Pose  # odometry after the action
    collided: bool = False
    obstacle: str | None = None  # id of what was hit
    distance_moved: float = 0.0  # metres actually travelled (ground truth)
    angle_turned: float = 0.0  # degrees actually turned (ground truth, clockwise)
    duration: float = 0.0  # simulated or wall seconds the motion took
