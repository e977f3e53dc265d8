"""Depth over ROS 2: the two encodings RGB-D drivers publish, and a robot that reads them."""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import threading
from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from brainnav.compose.robots import ROBOTS
from brainnav.errors import InvalidValue, RobotConnectionError
from brainnav.interfaces import Capability, observed_capabilities
from brainnav.perception.depth import DepthFreeSpace
from brainnav.ros2.depth_image import depth_to_metres

DEPTH_TOPIC = "/camera/depth/image_raw"


def _message(values: np.ndarray, encoding: str, *, big: bool = False,
             padding: int = 0) -> SimpleNamespace:
    dtype = values.dtype.newbyteorder(">" if big else "<")
    height, width = values.shape
    step = width * dtype.itemsize + padding
    rows = np.zeros((height, step), np.uint8)
    rows[:, : width * dtype.itemsize] = values.astype(dtype).view(np.uint8).reshape(height, -1)
    return SimpleNamespace(encoding=encoding, height=height, width=width, step=step,
                           is_bigendian=int(big), data=rows.tobytes())


@pytest.mark.parametrize("big", [False, True])
@pytest.mark.parametrize("padding", [0, 4])
def test_16uc1_millimetres_become_metres_and_zero_is_unknown(big: bool, padding: int) -> None:
    millimetres = np.array([[0, 1000, 2500], [65535, 300, 0]], dtype=np.uint16)
    metres = depth_to_metres(_message(millimetres, "16UC1", big=big, padding=padding))
    assert metres.dtype == np.float32 and metres.shape == (2, 3)
    assert np.isnan(metres[0, 0]) and np.isnan(metres[1, 2])  # no reading: not 0 m
    assert metres[0, 1:] == pytest.approx([1.0, 2.5])
    assert metres[1, :2] == pytest.approx([65.535, 0.3])


@pytest.mark.parametrize("big", [False, True])
def test_32fc1_metres_stay_metres(big: bool) -> None:
    values = np.array([[1.25, np.nan, 0.0], [np.inf, 3.5, 0.42]], dtype=np.float32)
    metres = depth_to_metres(_message(values, "32FC1", big=big, padding=2))
    assert metres[0, 0] == pytest.approx(1.25) and metres[1, 1] == pytest.approx(3.5)
    assert np.isnan(metres[0, 1]) and np.isnan(metres[0, 2]) and np.isinf(metres[1, 0])
    # whatever is unknown, the free-space check reads it as unknown
    assert DepthFreeSpace().measure(np.full((4, 4), np.nan, np.float32)).obstacle is None


def test_other_encodings_and_short_buffers_are_refused() -> None:
    message = _message(np.ones((2, 2), np.uint16), "16UC1")
    with pytest.raises(RobotConnectionError, match="unsupported depth encoding"):
        depth_to_metres(SimpleNamespace(**{**message.__dict__, "encoding": "rgb8"}))
    with pytest.raises(RobotConnectionError, match="rows of"):
        depth_to_metres(SimpleNamespace(**{**message.__dict__, "data": b"\x00" * 3}))


def test_a_depth_topic_makes_the_robot_provide_depth() -> None:
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot

    assert Capability.DEPTH not in Ros2Robot(Ros2Config()).provides
    config = Ros2Config(depth_topic=DEPTH_TOPIC)
    assert Capability.DEPTH in Ros2Robot(config).provides
    assert Capability.DEPTH in ROBOTS.get("ros2").provides(config)  # known before connect
    with pytest.raises(InvalidValue):
        Ros2Config(depth_topic="not a topic")


# ---------------------------------------------------------------- over real ROS 2
class _DepthCamera:
    """A node publishing a 16UC1 depth image (a wall 1 m ahead) at 20 Hz in its own context."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from sensor_msgs.msg import Image

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("fake_depth_camera", context=self.context)
        qos = QoSProfile(depth=2, reliability=ReliabilityPolicy.BEST_EFFORT)
        publisher = self.node.create_publisher(Image, DEPTH_TOPIC, qos)
        message = Image(height=48, width=64, encoding="16UC1", is_bigendian=0, step=128)
        message.data = np.full((48, 64), 1000, np.uint16).tobytes()
        self.node.create_timer(0.05, lambda: publisher.publish(message))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        with contextlib.suppress(Exception):  # the context shut down under it
            self.executor.spin()

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        self.context.try_shutdown()
        self.thread.join(timeout=2.0)


#: as tests/test_ros2.py serves the simulator: its own domain, discovery on localhost only;
#: without the simulator's own depth, so the fake camera is the only one on DEPTH_TOPIC
SERVE = [sys.executable, "-m", "brainnav", "sim", "serve", "--ros2", "--width", "160",
         "--height", "120", "--camera-rate", "20", "--scene", "lab", "--depth-encoding", "none"]
FAST = {"angular_speed": 2.5, "max_angular": 3.0, "linear_speed": 0.8, "max_linear": 1.0}


@pytest.fixture
def ros_server(monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[int, Any]]:
    pytest.importorskip("rclpy")
    from ros2_fakes import free_domain

    domain = free_domain(20, 99)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    process = subprocess.Popen(SERVE, env=env, text=True, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT)
    assert process.stdout is not None
    line = process.stdout.readline()
    assert "serving scene" in line, line
    camera = _DepthCamera(domain)
    try:
        yield domain, FAST
    finally:
        camera.close()
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()


def test_a_ros2_robot_reads_a_depth_topic_with_each_view(ros_server: tuple[int, Any]) -> None:
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot

    domain, fast = ros_server
    config = Ros2Config(domain_id=domain, topic_timeout=0.5, depth_topic=DEPTH_TOPIC, **fast)
    with Ros2Robot(config) as robot:
        observation = robot.capture()
    assert Capability.DEPTH in observed_capabilities(observation)
    for view in observation.views:
        assert view.depth is not None and view.depth.dtype == np.float32
        assert float(np.nanmedian(view.depth)) == pytest.approx(1.0)
        obstacle = DepthFreeSpace().measure(view.depth).obstacle
        assert obstacle is not None and math.isclose(obstacle, 1.0 - 0.161, abs_tol=0.01)


def test_a_ros2_robot_with_a_depth_topic_may_run_the_depth_perceiver() -> None:
    from brainnav.cli.main import build_parser
    from brainnav.cli.run_command import run_settings
    from brainnav.compose import Sections, resolve
    from brainnav.compose.composer import check_capabilities
    from brainnav.errors import UsageError

    def setup(*flags: str) -> Any:
        args = build_parser().parse_args(["run", "Go forward", "--robot", "ros2",
                                          "--perception", "depth", *flags])
        sections = Sections()
        for section, key, value, where in run_settings(args):
            sections.set(section, key, value, where)
        return resolve(sections)

    with pytest.raises(UsageError, match="needs depth"):
        check_capabilities(setup())
    check_capabilities(setup("--depth-topic", DEPTH_TOPIC))  # refused no more
