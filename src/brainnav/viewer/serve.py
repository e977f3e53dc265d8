"""What ``brainnav sim serve`` serves, in Rerun: each camera image it publishes with the robot's
true pose, its odometry and the path so far, over the scene's floor plan.

The simulator serving a robot runs no episode (the agent is the client), so there are no
steps: images are logged on a ``frame`` timeline (the image count) and ``served_time`` (seconds
since serving began). The agent's own view of the same run comes from its episode record
(``brainnav run --robot ros2 --sim-topics --view``).
"""

from __future__ import annotations

import logging
import time
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from brainnav.types import Pose
from brainnav.viewer import quiet_rerun

if TYPE_CHECKING:
    from brainnav.viewer.live import LiveSink

log = logging.getLogger(__name__)

TRAIL = 3000  # points of the path kept (five minutes at 10 images a second)


class ServeRecorder:
    """A callback for the server: ``recorder(rgb, true_pose, odometry)`` per published image."""

    def __init__(self, layout: Any, start: Pose, live: LiveSink | None = None,
                 path: str | Path | None = None) -> None:
        quiet_rerun()
        import rerun as rr

        from brainnav.viewer.logger import log_floor

        self.rec = rr.RecordingStream("brainnav-sim-serve", recording_id=str(uuid.uuid4()))
        sinks: list[Any] = list(live.sinks) if live is not None else []
        if path is not None:
            sinks.append(rr.FileSink(str(path)))
        self.rec.set_sinks(*sinks)
        self.live, self.path = live, path
        self.start = start
        self.frames = 0
        self.failed = False
        self._begun = time.monotonic()
        self._truth: list[tuple[float, float]] = []
        self._odometry: list[tuple[float, float]] = []
        log_floor(self.rec, layout)

    def __call__(self, rgb: np.ndarray, truth: Pose, odometry: Pose) -> None:
        if self.failed:
            return
        try:
            self._log(rgb, truth, odometry)
        except Exception as error:  # serving goes on without the viewer
            self.failed = True
            log.warning("the Rerun view of sim serve stopped (serving goes on): %s", error)

    def _log(self, rgb: np.ndarray, truth: Pose, odometry: Pose) -> None:
        import rerun as rr

        from brainnav.types import heading_vector

        self.rec.set_time("frame", sequence=self.frames)
        self.rec.set_time("served_time", duration=time.monotonic() - self._begun)
        self.rec.log("served/camera", rr.Image(rgb).compress(jpeg_quality=80))
        seen = odometry.in_world(self.start)  # odometry is anchored at the start pose
        self._truth = [*self._truth[-TRAIL:], (truth.x, -truth.y)]
        self._odometry = [*self._odometry[-TRAIL:], (seen.x, -seen.y)]
        self.rec.log("map/trajectory/true", rr.LineStrips2D([self._truth], colors=(20, 20, 20),
                                                            radii=0.02))
        self.rec.log("map/trajectory/odometry",
                     rr.LineStrips2D([self._odometry], colors=(200, 20, 60), radii=0.03))
        dx, dy = heading_vector(truth.heading)
        self.rec.log("map/robot", rr.Arrows2D(origins=[(truth.x, -truth.y)],
                                              vectors=[(0.45 * dx, -0.45 * dy)],
                                              colors=(200, 20, 60), radii=0.05))
        self.frames += 1

    def close(self) -> None:
        try:
            self.rec.flush()
            self.rec.disconnect()  # serving has ended: so does the process and its viewer
        except Exception as error:
            log.warning("could not finish the Rerun view of sim serve: %s", error)
