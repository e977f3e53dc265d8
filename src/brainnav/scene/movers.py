"""Things that move or appear during an episode: walking persons and dynamic obstacles."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from brainnav.scene.landing import ObstacleLanding
from brainnav.scene.layout import PlacedObject
from brainnav.scene.schema import DynamicObstacle, Person
from brainnav.types import Pose, heading_of

#: A walking person waits while the robot is closer than this (metres, centre to centre).
PERSON_CLEARANCE = 0.55


@dataclass
class Walker:
    """A person walking a polyline of waypoints at constant speed."""

    spec: Person
    body: PlacedObject
    travelled: float = 0.0
    points: np.ndarray = field(init=False)
    cumulative: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        points = np.array(self.spec.waypoints, dtype=float)
        if self.spec.loop and len(points) > 1:
            points = np.vstack([points, points[:1]])
        self.points = points
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=1) if len(points) > 1 else []
        self.cumulative = np.concatenate([[0.0], np.cumsum(lengths)])

    @property
    def total(self) -> float:
        return float(self.cumulative[-1])

    def pose_at(self, travelled: float) -> Pose:
        if self.total <= 0:
            return Pose(float(self.points[0, 0]), float(self.points[0, 1]), self.body.heading)
        s = travelled % self.total if self.spec.loop else min(travelled, self.total)
        index = int(np.searchsorted(self.cumulative, s, side="right") - 1)
        index = min(index, len(self.points) - 2)
        a, b = self.points[index], self.points[index + 1]
        seg = self.cumulative[index + 1] - self.cumulative[index]
        t = 0.0 if seg <= 0 else (s - self.cumulative[index]) / seg
        x, y = a + (b - a) * t
        return Pose(float(x), float(y), heading_of(*(b - a)))

    @property
    def pose(self) -> Pose:
        return self.pose_at(self.travelled)

    def advance(self, dt: float, time: float, robot_xy: tuple[float, float]) -> None:
        """Walk for ``dt`` seconds unless the robot stands in the way."""
        if time < self.spec.start_time or self.spec.speed <= 0:
            return
        nxt = self.pose_at(self.travelled + self.spec.speed * dt)
        if math.hypot(nxt.x - robot_xy[0], nxt.y - robot_xy[1]) < PERSON_CLEARANCE:
            return
        self.travelled += self.spec.speed * dt


@dataclass
class Appearing:
    """An obstacle that appears on the robot's way at a step or when the robot comes near."""

    spec: DynamicObstacle
    body: PlacedObject
    #: where an ``ahead`` obstacle lands in the scene (in the robot's way, never sealing a room)
    landing: ObstacleLanding
    placed: Pose | None = None

    def due(self, steps: int, robot: Pose) -> bool:
        if self.placed is not None:
            return False
        trigger = self.spec.trigger
        if trigger.step is not None:
            return steps >= trigger.step
        assert trigger.near is not None
        return math.hypot(robot.x - trigger.near[0], robot.y - trigger.near[1]) <= trigger.radius

    def place_for(self, robot: Pose) -> Pose:
        if self.spec.ahead is not None:
            return self.landing.pose(self.body, self.spec.ahead, robot)  # facing the robot
        assert self.spec.x is not None and self.spec.y is not None
        return Pose(self.spec.x, self.spec.y, self.spec.heading)
