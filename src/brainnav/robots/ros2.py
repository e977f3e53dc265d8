"""Any ROS 2 robot: ``/cmd_vel`` out, odometry and a camera image in, through rclpy.

rclpy (``pip install 'brainnav[ros2]'``, ROS 2 from PyPI) is imported when the robot is
created, never at import. The node spins on a daemon thread in its own rclpy context, so the
agent's thread only reads the latest messages and publishes velocities.

Frames: ROS odometry is x forward, y left, yaw counter-clockwise (REP 103); BrainNav poses are
x right, y forward, heading clockwise, anchored at the pose the robot had when it connected.

Against ``brainnav sim serve --ros2`` the robot also reads the simulator's side topics: the
ground-truth pose (for evaluation only), the scene name (so the runner can resolve the task's
goals from ``layout``) and the objects in view (so the offline ground-truth perceiver works).
"""

from __future__ import annotations

import json
import logging
import math
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from brainnav.errors import MissingDependencyError, RobotConnectionError, UsageError
from brainnav.robots.base import Robot
from brainnav.robots.safety import (
    MotorGuard,
    RobotSettings,
    SpeedLimits,
    capture_turning,
    execute_macro,
    require_fresh,
)
from brainnav.types import (
    Direction,
    MacroAction,
    MotionResult,
    ObjectSighting,
    Observation,
    Pose,
    View,
)

if TYPE_CHECKING:
    from brainnav.sim.layout import Layout

log = logging.getLogger(__name__)

#: Side topics of ``brainnav sim serve --ros2`` (see brainnav.sim.ros2_server).
SIM_GROUND_TRUTH = "/brainnav_sim/ground_truth"
SIM_SIGHTINGS = "/brainnav_sim/sightings"
SIM_SCENE = "/brainnav_sim/scene"

QoS = Literal["best_effort", "reliable"]


@dataclass(frozen=True)
class Ros2Config(RobotSettings):
    cmd_vel_topic: str = "/cmd_vel"
    odom_topic: str = "odom"  # the Limo driver publishes a relative "odom"
    image_topic: str = "/camera/color/image_raw"
    image_qos: QoS = "best_effort"  # cameras publish best effort; it also matches reliable
    odom_qos: QoS = "best_effort"
    odom_frame: str = ""  # expected header frame of odometry ("" = accept any)
    base_frame: str = ""  # expected child frame of odometry ("" = accept any)
    sim: bool = False  # also read the simulator's ground truth, scene and sightings
    ground_truth_topic: str | None = None  # a geometry_msgs/PoseStamped in the scene frame
    node_name: str = "brainnav"
    domain_id: int | None = None  # None: ROS_DOMAIN_ID from the environment
    step_length: float = 0.5
    linear_speed: float = 0.3
    angular_speed: float = 1.0
    max_linear: float = 0.6
    max_angular: float = 2.0
    turn_tolerance: float = 0.5
    move_tolerance: float = 0.005
    watchdog_timeout: float = 0.5  # s without a command while moving: publish zero
    topic_timeout: float = 1.0  # s without odometry (or a wanted image): connection lost
    connect_timeout: float = 10.0  # s to wait for the first odometry (discovery included)

    def __post_init__(self) -> None:
        for qos in (self.image_qos, self.odom_qos):
            if qos not in ("best_effort", "reliable"):
                raise UsageError(f"QoS is best_effort or reliable, not {qos!r}")
        if self.step_length <= 0 or self.linear_speed <= 0 or self.angular_speed <= 0:
            raise UsageError("step length and speeds must be positive")

    @property
    def truth_topic(self) -> str | None:
        return self.ground_truth_topic or (SIM_GROUND_TRUTH if self.sim else None)




# -------------------------------------------------------------------- message conversion
def yaw_of(quaternion: Any) -> float:
    """Yaw (radians, counter-clockwise) of a geometry_msgs Quaternion."""
    q = quaternion
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose_from_ros(x: float, y: float, yaw: float) -> Pose:
    """A REP 103 odometry pose (x forward, y left, yaw CCW) as a BrainNav pose."""
    return Pose(-y, x, -math.degrees(yaw))


def ros_from_pose(pose: Pose) -> tuple[float, float, float]:
    """Inverse of :func:`pose_from_ros`: (x, y, yaw)."""
    return pose.y, -pose.x, -math.radians(pose.heading)


def scene_pose_from_enu(x: float, y: float, yaw: float) -> Pose:
    """A scene-frame pose published as ENU (x east, y north, yaw CCW from east)."""
    return Pose(x, y, 90.0 - math.degrees(yaw))


_CHANNELS = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1}


def image_to_rgb(msg: Any) -> np.ndarray:
    """A sensor_msgs/Image (rgb8, bgr8, rgba8, bgra8, mono8) as (H, W, 3) uint8 RGB."""
    encoding = msg.encoding.lower()
    if encoding not in _CHANNELS:
        raise RobotConnectionError(f"unsupported image encoding {msg.encoding!r}; "
                                   f"publish one of {', '.join(_CHANNELS)}")
    channels = _CHANNELS[encoding]
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(msg.height, msg.step)
    pixels = raw[:, : msg.width * channels].reshape(msg.height, msg.width, channels)
    if channels == 1:
        return np.repeat(pixels, 3, axis=2)
    if encoding.startswith("bgr"):
        pixels = pixels[:, :, 2::-1]
    return np.ascontiguousarray(pixels[:, :, :3])


def sightings_from_json(text: str) -> tuple[tuple[int, int], tuple[ObjectSighting, ...], float]:
    """(stamp, objects, free distance) of a simulator sightings message."""
    data = json.loads(text)
    objects = tuple(ObjectSighting(**o) for o in data["objects"])
    return (int(data["stamp"][0]), int(data["stamp"][1])), objects, float(data["free_distance"])


# ---------------------------------------------------------------------------- the node
@dataclass
class _Latest:
    """Latest message of a topic, when it arrived (monotonic) and how many came."""

    message: Any = None
    time: float | None = None
    count: int = 0
    first: float | None = None

    def put(self, message: Any) -> None:
        now = time.monotonic()
        self.message, self.time, self.count = message, now, self.count + 1
        self.first = self.first or now

    def rate(self) -> float:
        if self.count < 2 or self.first is None or self.time is None:
            return 0.0
        return (self.count - 1) / max(self.time - self.first, 1e-9)


class Ros2Link:
    """The rclpy side: one node in its own context, spinning on a daemon thread."""

    def __init__(self, config: Ros2Config) -> None:
        try:
            import rclpy
            from rclpy.executors import SingleThreadedExecutor
            from rclpy.signals import SignalHandlerOptions
        except ImportError as error:
            raise MissingDependencyError("rclpy", "ros2") from error
        self.config = config
        self._rclpy = rclpy
        self.context = rclpy.Context()
        # no rclpy signal handlers: Ctrl-C must reach the agent as KeyboardInterrupt
        rclpy.init(context=self.context, domain_id=config.domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(config.node_name, context=self.context)
        self.lock = threading.Lock()
        self.topics: dict[str, _Latest] = {}
        self.sightings: dict[tuple[int, int], tuple[tuple[ObjectSighting, ...], float]] = {}
        self._create_endpoints()
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name="brainnav-ros2", daemon=True)
        self._thread.start()

    def _qos(self, kind: QoS, depth: int = 5) -> Any:
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        reliability = (ReliabilityPolicy.BEST_EFFORT if kind == "best_effort"
                       else ReliabilityPolicy.RELIABLE)
        return QoSProfile(depth=depth, reliability=reliability)

    def _create_endpoints(self) -> None:
        from geometry_msgs.msg import PoseStamped, Twist
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile
        from sensor_msgs.msg import Image
        from std_msgs.msg import String

        cfg, node = self.config, self.node
        self.twist_type = Twist
        self.cmd_vel = node.create_publisher(Twist, cfg.cmd_vel_topic, 10)
        self._subscribe(Odometry, cfg.odom_topic, "odom", self._qos(cfg.odom_qos))
        self._subscribe(Image, cfg.image_topic, "image", self._qos(cfg.image_qos, 2))
        if cfg.truth_topic:
            self._subscribe(PoseStamped, cfg.truth_topic, "truth", self._qos("best_effort"))
        if cfg.sim:
            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._subscribe(String, SIM_SCENE, "scene", latched)
            node.create_subscription(String, SIM_SIGHTINGS, self._on_sightings, 10)

    def _subscribe(self, kind: Any, topic: str, key: str, qos: Any) -> None:
        latest = self.topics.setdefault(key, _Latest())

        def callback(message: Any) -> None:
            with self.lock:
                latest.put(message)

        self.node.create_subscription(kind, topic, callback, qos)

    def _on_sightings(self, message: Any) -> None:
        stamp, objects, free = sightings_from_json(message.data)
        with self.lock:
            self.sightings[stamp] = (objects, free)
            while len(self.sightings) > 50:  # keep the last few seconds only
                del self.sightings[next(iter(self.sightings))]

    def _spin(self) -> None:
        try:
            self.executor.spin()
        except Exception:  # shutting the context down ends spin() with an exception
            log.debug("ROS 2 executor stopped", exc_info=True)

    def latest(self, key: str) -> _Latest:
        with self.lock:
            item = self.topics.get(key, _Latest())
            return _Latest(item.message, item.time, item.count, item.first)

    def publish(self, linear: float, angular: float) -> None:
        message = self.twist_type()
        message.linear.x, message.angular.z = float(linear), float(angular)
        self.cmd_vel.publish(message)

    def close(self) -> None:
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            self.context.try_shutdown()
        self._thread.join(timeout=2.0)


# --------------------------------------------------------------------------- the robot
class Ros2Robot(Robot):
    """A ROS 2 robot: four views by turning in place, closed-loop motion on odometry."""

    name = "ros2"

    def __init__(self, config: Ros2Config | None = None) -> None:
        self.config = config or Ros2Config()
        self.step_length = self.config.step_length
        self.tuning = self.config.tuning()
        self.link = Ros2Link(self.config)
        self.guard = MotorGuard(self.link.publish,
                                SpeedLimits(self.config.max_linear, self.config.max_angular),
                                self.config.watchdog_timeout)
        self._closed = False
        self._layout: Layout | None = None
        try:
            self._origin = self._wait_for_odometry()
        except BaseException:
            self.close()
            raise
        self._begin = time.monotonic()

    def _wait_for_odometry(self) -> Pose:
        deadline = time.monotonic() + self.config.connect_timeout
        while time.monotonic() < deadline:
            odom = self.link.latest("odom")
            if odom.message is not None:
                self._check_frames(odom.message)
                return self._ros_pose(odom.message)
            time.sleep(0.02)
        raise RobotConnectionError(
            f"no odometry on {self.config.odom_topic!r} within {self.config.connect_timeout:.0f}"
            " s: is the robot driver running, ROS_DOMAIN_ID the same on both sides, and the "
            "topic name right (`ros2 topic list`)?")

    def _check_frames(self, message: Any) -> None:
        cfg = self.config
        if cfg.odom_frame and message.header.frame_id != cfg.odom_frame:
            log.warning("odometry frame is %r, expected %r", message.header.frame_id,
                        cfg.odom_frame)
        if cfg.base_frame and message.child_frame_id != cfg.base_frame:
            log.warning("odometry child frame is %r, expected %r", message.child_frame_id,
                        cfg.base_frame)

    @staticmethod
    def _ros_pose(message: Any) -> Pose:
        p = message.pose.pose
        return pose_from_ros(p.position.x, p.position.y, yaw_of(p.orientation))

    # the Chassis protocol of the closed loops
    def command(self, linear: float, angular: float) -> None:
        self.pose()  # refuse to drive blind
        self.guard.command(linear, angular)

    def pose(self) -> Pose:
        odom = self.link.latest("odom")
        try:
            require_fresh(odom.time, self.config.topic_timeout,
                          f"odometry on {self.config.odom_topic!r}")
        except RobotConnectionError:
            self.stop()
            raise
        return self._ros_pose(odom.message).relative_to(self._origin)

    # ---------------------------------------------------------------------- sensing
    def _fresh_image(self, after: float) -> Any:
        """The first image that arrived after ``after`` (monotonic): taken with the robot
        still, not one queued during the turn."""
        deadline = after + self.config.topic_timeout + 0.5
        while True:
            image = self.link.latest("image")
            if image.time is not None and image.time > after:
                return image.message
            if time.monotonic() > deadline:
                self.stop()
                raise RobotConnectionError(
                    f"camera went silent: no image on {self.config.image_topic!r} for "
                    f"{time.monotonic() - after:.1f} s (QoS {self.config.image_qos}); the "
                    "robot was stopped")
            time.sleep(0.005)

    def _sightings_for(self, message: Any) -> tuple[tuple[ObjectSighting, ...], float]:
        if not self.config.sim:
            return (), math.inf
        stamp = (int(message.header.stamp.sec), int(message.header.stamp.nanosec))
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            with self.link.lock:
                found = self.link.sightings.get(stamp)
            if found is not None:
                return found
            time.sleep(0.005)
        log.warning("no simulator sightings for the image at %s", stamp)
        return (), math.inf

    def capture(self) -> Observation:
        def grab(direction: Direction, heading: float) -> View:
            message = self._fresh_image(time.monotonic())
            objects, free = self._sightings_for(message)
            return View(direction=direction, heading=heading, rgb=image_to_rgb(message),
                        objects=objects, free_distance=free)

        views, pose = capture_turning(self, grab, self.tuning)
        return Observation(views=views, pose=pose, time=time.monotonic() - self._begin)

    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        truth = self.ground_truth if self.config.truth_topic else None
        return execute_macro(self, action, distance, self.step_length, self.tuning, truth)

    def stop(self) -> None:
        self.guard.stop()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            self.guard.close()
            time.sleep(0.05)  # let the zero velocity leave before the node goes
        finally:
            self.link.close()

    # ------------------------------------------------------------------- evaluation
    def ground_truth(self) -> Pose | None:
        if not self.config.truth_topic:
            return None
        truth = self.link.latest("truth")
        if truth.message is None:
            return None
        p = truth.message.pose
        return scene_pose_from_enu(p.position.x, p.position.y, yaw_of(p.orientation))

    @property
    def scene_name(self) -> str | None:
        """The scene a ``brainnav sim serve --ros2`` server simulates (None otherwise)."""
        if not self.config.sim:
            return None
        deadline = time.monotonic() + self.config.connect_timeout
        while time.monotonic() < deadline:
            scene = self.link.latest("scene")
            if scene.message is not None:
                return str(scene.message.data)
            time.sleep(0.02)
        log.warning("the simulator did not say which scene it serves")
        return None

    @property
    def layout(self) -> Layout | None:
        """The served scene's geometry, so the runner can resolve a task's goals."""
        if self._layout is None and (name := self.scene_name) is not None:
            from brainnav.sim.layout import resolve
            from brainnav.sim.loader import load_scene

            self._layout = resolve(load_scene(name))
        return self._layout

    def environment_signature(self) -> str:
        scene = self.scene_name
        return f"ros2:sim:{scene}" if scene else f"ros2:{self.config.odom_topic}"

    def rates(self) -> dict[str, float]:
        """Messages per second seen so far on odometry and the camera."""
        return {key: self.link.latest(key).rate() for key in ("odom", "image")}
