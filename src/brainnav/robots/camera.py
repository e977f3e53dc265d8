"""Cameras for real robots: a UVC camera through OpenCV, and a synthetic one for checks.

The Limo Pro's Orbbec DaBai works as a UVC camera, so OpenCV's ``VideoCapture`` reads it by
index (``0``) or device path (``/dev/video0``). OpenCV is imported only when a camera opens.
"""

from __future__ import annotations

import logging
import time
from typing import Protocol

import numpy as np

from brainnav.errors import MissingDependencyError, RobotError

log = logging.getLogger(__name__)

#: ``--camera synthetic``: a test pattern, to run and check a robot without its camera.
SYNTHETIC = "synthetic"


class Camera(Protocol):
    def read(self) -> np.ndarray:
        """A fresh RGB frame, (H, W, 3) uint8."""

    def close(self) -> None: ...


class SyntheticCamera:
    """A grey gradient with a frame counter band, so consecutive frames differ."""

    def __init__(self, width: int = 320, height: int = 240) -> None:
        self.width, self.height = width, height
        self.frames = 0

    def read(self) -> np.ndarray:
        self.frames += 1
        row = np.linspace(40, 200, self.width, dtype=np.uint8)
        image = np.repeat(np.repeat(row[None, :, None], self.height, 0), 3, 2)
        image[: max(1, self.height // 20), :, 0] = self.frames % 256
        return image

    def close(self) -> None:
        pass


class OpenCVCamera:
    """A UVC camera. ``read`` drops frames the driver buffered, so the picture is current."""

    def __init__(self, source: int | str, width: int | None = None, height: int | None = None,
                 flush: int = 4) -> None:
        try:
            import cv2
        except ImportError as error:
            raise MissingDependencyError("opencv-python-headless", "limo") from error
        self._cv2 = cv2
        self.source = source
        self.flush = flush
        self._capture = cv2.VideoCapture(source)
        if not self._capture.isOpened():
            self._capture.release()
            raise RobotError(f"cannot open camera {source!r}: no such device, or it is busy "
                             "(check `ls /dev/video*`, or pass --camera synthetic to run "
                             "without one)")
        if width and height:
            self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, width)
            self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, height)

    def read(self) -> np.ndarray:
        # the driver queues a few frames; those were taken before the robot stopped turning
        for _ in range(self.flush):
            self._capture.grab()
        ok, frame = self._capture.read()
        if not ok or frame is None:
            raise RobotError(f"camera {self.source!r} returned no frame")
        return self._cv2.cvtColor(frame, self._cv2.COLOR_BGR2RGB)

    def close(self) -> None:
        self._capture.release()


def open_camera(source: int | str | None, width: int | None = None,
                height: int | None = None) -> Camera:
    """``synthetic``, a device index ("0" counts as 0), or a path or URL OpenCV accepts."""
    if source is None:
        raise RobotError("no camera configured; pass --camera INDEX|PATH (or synthetic)")
    if source == SYNTHETIC:
        return SyntheticCamera(width or 320, height or 240)
    if isinstance(source, str) and source.isdigit():
        source = int(source)
    return OpenCVCamera(source, width, height)


def measure_rate(camera: Camera, frames: int = 10) -> tuple[tuple[int, int], float]:
    """((width, height), frames per second) over ``frames`` reads."""
    first = camera.read()
    begin = time.perf_counter()
    for _ in range(frames):
        camera.read()
    elapsed = max(time.perf_counter() - begin, 1e-9)
    return (int(first.shape[1]), int(first.shape[0])), frames / elapsed
