"""Taking the four views by turning in place, pipelined: each view handed on as it is taken.

Sequential capture (:func:`brainnav.robots.safety.capture_turning`) turns front, right, back,
left, then back to the front, and only then lets the agent perceive. Pipelined capture:

* hands each view on (``on_view``) the moment it is taken, so a model can look at it while
  the robot turns to the next;
* starts from the heading the robot faces and goes clockwise, and does not turn back to the
  front at the end: the robot keeps facing the last view, and :class:`StepFront` makes the
  next motion's first turn relative to the step's front, so the turn back is folded into it
  (a decision to turn left from facing the left view turns not at all);
* reuses the views of the last observation at the same headings when the robot has not moved
  from where it was taken (a turn in place, a refused move): no turn, no picture, no call.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

from brainnav.interfaces.robot import ViewSink
from brainnav.robots.safety import Chassis, MotionTuning, grid_heading, turn_to
from brainnav.types import (
    Direction,
    MacroAction,
    Observation,
    Pose,
    View,
    heading_difference,
    normalize_heading,
)

log = logging.getLogger(__name__)

#: Metres the robot may have drifted and still count as not moved (odometry noise while
#: turning in place is millimetres; a step is 0.5 m).
REUSE_DISTANCE = 0.05


def quarter(heading: float) -> int:
    """The quarter turn (0-3) a heading is nearest: views are matched by it."""
    return round(normalize_heading(heading) / 90.0) % 4


class StepFront:
    """The heading of the step's front while the robot faces another view.

    Set by a pipelined capture, taken (once) by the next motion, which turns relative to it.
    Cleared by nothing else: a step that does not move keeps its front for the next capture,
    so that capture's views are labelled as this step's were.
    """

    def __init__(self) -> None:
        self.heading: float | None = None
        #: a straight move was commanded since the last capture: its views are stale however
        #: little the odometry (which may lag under load) says the robot has moved
        self.translated = False

    def face(self, chassis: Chassis, tuning: MotionTuning) -> None:
        """Turn back to the step's front now (it stays the motion's reference)."""
        if self.heading is None or abs(heading_difference(
                self.heading, chassis.pose().heading)) <= tuning.turn_tolerance:
            return
        if turn_to(chassis, self.heading, tuning).blocked:
            log.warning("the turn back to the front was blocked")

    def take(self, action: MacroAction) -> float | None:
        """The front for ``action``'s turn (once), noting whether the action moves."""
        self.translated = self.translated or bool(action.translation)
        heading, self.heading = self.heading, None
        return heading


def capture_pipelined(chassis: Chassis, grab: Callable[[Direction, float], View],
                      tuning: MotionTuning, on_view: ViewSink, known: Observation | None,
                      front: StepFront) -> tuple[tuple[View, ...], Pose]:
    """The views (in Direction order) and the pose (heading: the step's front)."""
    pose = chassis.pose()
    origin = front.heading if front.heading is not None else grid_heading(pose.heading)
    reusable = {} if front.translated else _reusable(pose, known)
    front.translated = False
    start = Direction.towards(heading_difference(grid_heading(pose.heading), origin))
    views: dict[Direction, View] = {}
    for k in range(4):
        direction = Direction((int(start) + k) % 4)
        heading = normalize_heading(origin + direction.offset)
        old = reusable.get(quarter(heading))
        if old is not None:  # not moved since: the same picture from the same place
            views[direction] = View(direction=direction, heading=heading, rgb=old.rgb,
                                    depth=old.depth)
            continue
        if abs(heading_difference(heading, chassis.pose().heading)) > tuning.turn_tolerance:
            result = turn_to(chassis, heading, tuning)
            if result.blocked:
                log.warning("the turn to the %s view was blocked; the view may be off",
                            direction.label)
        view = grab(direction, heading)
        views[direction] = view
        on_view(view)  # may raise (a failed model call): no further turn then
    front.heading = origin
    return tuple(views[d] for d in Direction), Pose(pose.x, pose.y, origin)


def _reusable(pose: Pose, known: Observation | None) -> dict[int, View]:
    if known is None or math.hypot(pose.x - known.pose.x,
                                   pose.y - known.pose.y) > REUSE_DISTANCE:
        return {}
    return {quarter(v.heading): v for v in known.views}


__all__ = ["REUSE_DISTANCE", "StepFront", "capture_pipelined", "quarter"]
