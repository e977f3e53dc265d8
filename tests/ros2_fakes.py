"""A small fake ROS 2 robot in the test's own process (its own rclpy context, its own
thread): odometry integrated from the velocity it receives, a camera, and whatever a test
asks for (a latched /amcl_pose, /clock, a clock of its own, images stamped late, a
TwistStamped controller, a depth topic of a chosen QoS).

It stands in for the deployed robots' drivers where MuJoCo is not the point: no world, no
subprocess, so a test starts in a fraction of a second."""

from __future__ import annotations

import contextlib
import ctypes
import math
import random
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from brainnav.ros2.messages import set_yaw
from brainnav.ros2.node import Ros2Node

# ------------------------------------------------------------- domains and servers
#: Fast DDS's ports (RTPS well-known ports: PB 7400, DG 250, offset d1 10, PG 2): participant
#: ``i`` of domain ``d`` receives discovery on 7400 + 250 d + 10 + 2 i, bound exclusively.
_PB, _DG, _D1, _PG = 7400, 250, 10, 2
#: Participants looked for on a domain (a test's server and its clients are a handful).
_PARTICIPANTS = 8


def domain_in_use(domain: int) -> bool:
    """Whether a DDS participant on this machine uses ``domain``: one of its first
    participants' discovery ports is taken (Fast DDS binds them exclusively; it is the RMW
    of the wheels). Instant, and needs no rclpy context of our own."""
    for participant in range(_PARTICIPANTS):
        port = _PB + _DG * domain + _D1 + _PG * participant
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            try:
                probe.bind(("0.0.0.0", port))
            except OSError:
                return True
    return False


def free_domain(low: int, high: int) -> int:
    """A random ROS_DOMAIN_ID from ``low`` to ``high`` (inclusive) that no participant on
    this machine uses. A random pick alone collides with another run's server (another test
    process, or a server a killed pytest left behind): the robot then hears two simulators,
    and two NavigateToPose servers answer its goals."""
    candidates = list(range(low, high + 1))
    random.shuffle(candidates)
    for domain in candidates:
        if not domain_in_use(domain):
            return domain
    raise RuntimeError(f"every ROS_DOMAIN_ID from {low} to {high} is in use on this machine "
                       "(servers of killed test runs? `ss -ulnp` names their pids)")


def use_free_domain(environ: Any, low: int, high: int) -> int:
    """A free domain (:func:`free_domain`), set for this test's nodes and children through
    ``environ`` (pytest's monkeypatch), discovery kept to this machine."""
    number = free_domain(low, high)
    environ.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    environ.setenv("ROS_DOMAIN_ID", str(number))
    return number


@contextlib.contextmanager
def fake_robots(domain: int) -> Iterator[Callable[..., FakeRobot]]:
    """``start(**FakeSettings fields)`` starts a fake robot on ``domain``; all are closed
    at the end."""
    robots: list[FakeRobot] = []

    def start(**settings: Any) -> FakeRobot:
        robots.append(FakeRobot(FakeSettings(**settings), domain))
        return robots[-1]

    try:
        yield start
    finally:
        for robot in robots:
            robot.close()


def stop_server(process: subprocess.Popen[Any]) -> None:
    """Stop a test's ``sim serve`` as Ctrl-C does (it shuts its node down), killing it if it
    has not ended within 10 s."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()


def die_with_parent() -> None:
    """``preexec_fn`` of a test's server: the kernel kills it when the test process ends,
    however it ends. A module-scoped fixture's teardown never runs when pytest is killed (a
    ``timeout``, Ctrl-C twice), and the server would serve its domain for ever."""
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


# ---------------------------------------------------------------------- the fake
@dataclass
class FakeSettings:
    cmd_vel_type: str = "Twist"  # or "TwistStamped" (a Jazzy diff_drive_controller)
    clock_ahead: float = 0.0  # s the robot's stamps are ahead of the system clock
    image_lag: float = 0.0  # s the images' stamps are behind the odometry's
    odom_rate: float = 50.0
    camera_rate: float = 10.0
    depth_topic: str | None = None
    depth_best_effort: bool = True
    sim_clock: float | None = None  # publish /clock from this many seconds on
    amcl_pose: tuple[float, float] | None = None  # publish it once, before anyone listens
    amcl_latched: bool = True


class FakeRobot:
    """Start it, point a Ros2Robot at its domain, :meth:`close` it."""

    def __init__(self, settings: FakeSettings | None = None, domain_id: int | None = None
                 ) -> None:
        from geometry_msgs.msg import PoseWithCovarianceStamped, Twist, TwistStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import Image

        self.settings = s = settings or FakeSettings()
        self.ros = Ros2Node("fake_robot", domain_id)
        node = self.ros.node
        self.lock = threading.Lock()
        self.x = self.y = self.yaw = 0.0
        self.command = (0.0, 0.0)  # kept for ever, as drivers without a timeout do
        self.commands = 0
        #: every command as received: (monotonic time, linear, angular, frame or None)
        self.history: list[tuple[float, float, float, str | None]] = []
        self.frames: set[str] = set()
        self._odometry_type, self._image_type = Odometry, Image
        kind = TwistStamped if s.cmd_vel_type == "TwistStamped" else Twist
        node.create_subscription(kind, "/cmd_vel", self._on_cmd_vel, 10)
        self.odom = node.create_publisher(Odometry, "odom", 10)
        self.image = node.create_publisher(Image, "/camera/color/image_raw", 2)
        self.depth = None
        if s.depth_topic:
            reliability = (ReliabilityPolicy.BEST_EFFORT if s.depth_best_effort
                           else ReliabilityPolicy.RELIABLE)
            self.depth = node.create_publisher(Image, s.depth_topic,
                                               QoSProfile(depth=2, reliability=reliability))
        self.clock = None
        self._sim_time = s.sim_clock
        if s.sim_clock is not None:
            from rosgraph_msgs.msg import Clock

            self._clock_type = Clock
            self.clock = node.create_publisher(Clock, "/clock", 10)
        if s.amcl_pose is not None:
            durability = (DurabilityPolicy.TRANSIENT_LOCAL if s.amcl_latched
                          else DurabilityPolicy.VOLATILE)
            self.amcl = node.create_publisher(
                PoseWithCovarianceStamped, "/amcl_pose",
                QoSProfile(depth=1, durability=durability,
                           reliability=ReliabilityPolicy.RELIABLE))
            pose = PoseWithCovarianceStamped()
            pose.header.frame_id = "map"
            pose.header.stamp = self._stamp()
            pose.pose.pose.position.x, pose.pose.pose.position.y = s.amcl_pose
            pose.pose.pose.orientation.w = 1.0
            self.amcl.publish(pose)  # once: AMCL publishes again only after motion
        node.create_timer(1.0 / s.odom_rate, self._tick)
        node.create_timer(1.0 / s.camera_rate, self._publish_image)
        self.ros.start("fake-robot")

    def _now(self) -> float:
        if self._sim_time is not None:
            return self._sim_time
        return self.ros.now_ns() / 1e9

    def _stamp(self, behind: float = 0.0) -> Any:
        from builtin_interfaces.msg import Time

        ns = round((self._now() + self.settings.clock_ahead - behind) * 1e9)
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def _on_cmd_vel(self, message: Any) -> None:
        received = time.monotonic()
        twist = getattr(message, "twist", message)
        frame = message.header.frame_id if hasattr(message, "header") else None
        with self.lock:
            self.command = (float(twist.linear.x), float(twist.angular.z))
            self.commands += 1
            self.history.append((received, *self.command, frame))
            if frame is not None:
                self.frames.add(frame)

    def _tick(self) -> None:
        dt = 1.0 / self.settings.odom_rate
        if self.clock is not None and self._sim_time is not None:
            self._sim_time += dt
            self.clock.publish(self._clock_type(clock=self._stamp()))
        with self.lock:
            linear, angular = self.command
            self.yaw += angular * dt
            self.x += linear * dt * math.cos(self.yaw)
            self.y += linear * dt * math.sin(self.yaw)
            x, y, yaw = self.x, self.y, self.yaw
        odom = self._odometry_type()
        odom.header.stamp, odom.header.frame_id = self._stamp(), "odom"
        odom.child_frame_id = "base_link"
        odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
        set_yaw(odom.pose.pose.orientation, yaw)
        self.odom.publish(odom)

    def _publish_image(self) -> None:
        stamp = self._stamp(self.settings.image_lag)
        image = self._image_type(height=4, width=4, encoding="rgb8", step=12,
                                 data=bytes(48))
        image.header.stamp, image.header.frame_id = stamp, "camera_color_optical_frame"
        self.image.publish(image)
        if self.depth is not None:
            depth = self._image_type(height=4, width=4, encoding="32FC1", step=16,
                                     data=bytes(64))
            depth.header.stamp = stamp
            self.depth.publish(depth)

    def first_zero_after(self, since: float) -> tuple[float, str | None] | None:
        """(seconds from ``since``, frame) of the first zero velocity received after it."""
        with self.lock:
            history = list(self.history)
        return next(((t - since, frame) for t, linear, angular, frame in history
                     if t >= since and linear == angular == 0.0), None)

    @property
    def moving(self) -> bool:
        with self.lock:
            return self.command != (0.0, 0.0)

    @property
    def heading(self) -> float:
        with self.lock:
            return self.yaw

    def close(self) -> None:
        self.ros.close()
