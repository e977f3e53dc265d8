"""Any ROS 2 robot: ``/cmd_vel`` out, odometry and a camera image in, through rclpy.

rclpy (``pip install 'brainnav[ros2]'``, ROS 2 from PyPI) is imported when the robot is
created, never at import. The node spins on a daemon thread in its own rclpy context, so the
agent's thread only reads the latest messages and publishes velocities.

Building the robot opens nothing; :meth:`Ros2Robot.connect` (``with robot:``) starts the node
and waits for odometry. Frames and message conversions are in :mod:`brainnav.ros2_protocol`;
poses are anchored at the pose the robot had when it connected.

A real robot's observations carry colour images (``provides`` RGB) and, with ``depth_topic``
set (an RGB-D camera such as the Limo Pro's Orbbec DaBai: ``/camera/depth/image_raw``, 32FC1
metres or 16UC1 millimetres, see :mod:`brainnav.robots.ros2_depth`), a depth image per view
(DEPTH). Against
``brainnav sim serve --ros2`` with ``sim=True`` the robot also reads the simulator's side
topics: the ground-truth pose (for evaluation only), the scene name (so the runner can resolve
the task's goals from ``layout``) and the truth about each image (objects in view, free
distance), which it hands on apart from the views, in ``Observation.truth``, so the offline
ground-truth perceiver works; such a robot also provides SIM_TRUTH.
"""

from __future__ import annotations

import logging
import re
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np

from brainnav.errors import InvalidValue, MissingDependencyError, RobotConnectionError
from brainnav.interfaces.robot import FaceFront, SensingMode, ViewSink
from brainnav.robots.base import Capability, Robot
from brainnav.robots.ros2_depth import depth_to_metres
from brainnav.robots.safety import (
    LinkMonitor,
    MotorGuard,
    RobotSettings,
    SpeedLimits,
    capture_turning,
    execute_macro,
    require_fresh,
)
from brainnav.robots.views import StepFront, capture_pipelined
from brainnav.ros2_protocol import (
    SIM_GROUND_TRUTH,
    SIM_SCENE,
    SIM_SIGHTINGS,
    Stamp,
    image_to_rgb,
    pose_from_ros,
    ros_from_pose,
    scene_pose_from_enu,
    stamp_of,
    truth_from_json,
    yaw_of,
)
from brainnav.types import (
    Direction,
    MacroAction,
    MotionResult,
    Observation,
    Pose,
    SimTruth,
    View,
    ViewTruth,
)

if TYPE_CHECKING:
    from brainnav.sim.layout import Layout

log = logging.getLogger(__name__)

# the conversions stay importable from here, where robot code has always found them
__all__ = ["SIM_GROUND_TRUTH", "SIM_SCENE", "SIM_SIGHTINGS", "Ros2Config", "Ros2Link",
           "Ros2Robot", "image_to_rgb", "pose_from_ros", "ros_from_pose", "scene_pose_from_enu",
           "yaw_of"]

#: Images tried for one view before the simulator's missing truth is an error.
TRUTH_ATTEMPTS = 3
#: What to check when the robot's topics go silent (the end of a LinkLostError's message).
LINK_CHECK = ("that the robot's drivers are running and publishing (`ros2 topic hz {topic}`), "
              "the network, and that ROS_DOMAIN_ID and the RMW are the same on both sides")

QoS = Literal["best_effort", "reliable"]


#: A ROS 2 topic name (absolute, relative or private), as rclpy validates it on use.
_TOPIC = re.compile(r"(~/|/)?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*|~")
_NODE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True)
class Ros2Config(RobotSettings):
    cmd_vel_topic: str = "/cmd_vel"
    odom_topic: str = "odom"  # the Limo driver publishes a relative "odom"
    image_topic: str = "/camera/color/image_raw"
    image_qos: QoS = "best_effort"  # cameras publish best effort; it also matches reliable
    #: a depth image topic (sensor_msgs/Image 32FC1 m or 16UC1 mm), None: no depth is read
    depth_topic: str | None = None
    depth_qos: QoS = "best_effort"
    depth_hfov: float = 71.0  # the depth camera's horizontal field of view, degrees (DaBai)
    camera_height: float = 0.23  # metres from the floor to the depth camera
    camera_pitch: float = 0.0  # degrees the depth camera looks below the horizon
    _signed: ClassVar[frozenset[str]] = RobotSettings._signed | {"camera_pitch"}
    odom_qos: QoS = "best_effort"
    odom_frame: str = ""  # expected header frame of odometry ("" = accept any)
    base_frame: str = ""  # expected child frame of odometry ("" = accept any)
    #: without odometry on odom_topic, take the pose from /tf's odom_frame -> base_frame
    #: ("odom" -> "base_link" when those are empty), as a robot whose driver only
    #: broadcasts tf needs (needs tf2_msgs: tools/ros2/build_tf2_msgs.sh)
    use_tf: bool = True
    tf_topic: str = "/tf"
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
    # the limits every motion stays within (see RobotSettings.check_limits)
    max_step_length: float = 2.0  # metres
    max_turn: float = 360.0  # degrees in one turn
    top_linear: float = 1.0  # m/s
    top_angular: float = 3.0  # rad/s
    time_margin: float = 3.0  # a motion may take 3x its time at cruising speed ...
    time_slack: float = 4.0  # ... plus 4 s, then it is stopped and reported
    #: pipelined: each view is perceived while the robot turns to the next (docs/robots.md);
    #: with ``sim`` (the simulator's truth per view) capture stays sequential
    sensing: SensingMode = "pipelined"
    #: after a pipelined capture: turn back to the front while the model answers (the
    #: robot waits then anyway), or keep facing the last view and fold the turn back into
    #: the next motion (on-move: a left turn then costs nothing, a forward move a turn)
    face_front: FaceFront = "while-waiting"

    def __post_init__(self) -> None:
        if self.sensing not in ("sequential", "pipelined"):
            raise InvalidValue("sensing", "sensing is sequential or pipelined")
        if self.face_front not in ("on-move", "while-waiting"):
            raise InvalidValue("face_front", "face_front is on-move or while-waiting")
        for key in ("image_qos", "odom_qos", "depth_qos"):
            qos = getattr(self, key)
            if qos not in ("best_effort", "reliable"):
                raise InvalidValue(key, f"QoS is best_effort or reliable, not {qos!r}")
        for key in ("cmd_vel_topic", "odom_topic", "image_topic", "ground_truth_topic",
                    "depth_topic", "tf_topic"):
            topic = getattr(self, key)
            if topic is not None and not _TOPIC.fullmatch(topic):
                raise InvalidValue(key, f"{key} {topic!r} is not a ROS 2 topic name (words of "
                                   "letters, digits and '_', not starting with a digit, "
                                   "joined by '/'; optionally starting with '/' or '~/')")
        if not 1.0 <= self.depth_hfov <= 170.0:
            raise InvalidValue("depth_hfov", f"depth_hfov is from 1 to 170 degrees, not "
                               f"{self.depth_hfov}")
        if not 0.0 < self.camera_height < 5.0 or not -60.0 <= self.camera_pitch <= 60.0:
            raise InvalidValue("camera_height", "the depth camera sits 0 to 5 m above the floor "
                               f"(not {self.camera_height}) and looks at most 60 degrees down "
                               f"or up (not {self.camera_pitch})")
        if not _NODE.fullmatch(self.node_name):
            raise InvalidValue("node_name", f"node_name {self.node_name!r} is not a ROS 2 node "
                               "name (letters, digits and '_', not starting with a digit)")
        self.check_limits()

    @property
    def truth_topic(self) -> str | None:
        return self.ground_truth_topic or (SIM_GROUND_TRUTH if self.sim else None)

    @property
    def tf_frames(self) -> tuple[str, str]:
        """(parent, child) of the transform that stands in for odometry on /tf."""
        return self.odom_frame or "odom", self.base_frame or "base_link"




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
        self.sightings: dict[Stamp, ViewTruth] = {}  # the simulator's truth, by image stamp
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
        if cfg.depth_topic:
            self._subscribe(Image, cfg.depth_topic, "depth", self._qos(cfg.depth_qos, 2))
        if cfg.truth_topic:
            self._subscribe(PoseStamped, cfg.truth_topic, "truth", self._qos("best_effort"))
        if cfg.sim:
            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._subscribe(String, SIM_SCENE, "scene", latched)
            node.create_subscription(String, SIM_SIGHTINGS, self._on_sightings, 10)
        if cfg.use_tf:
            self._subscribe_tf()

    def _subscribe_tf(self) -> None:
        """Keep the latest odom -> base_link of /tf under "tf" (a TransformStamped)."""
        try:
            from tf2_msgs.msg import TFMessage
        except ImportError:  # PyPI has no tf2_msgs: without it, odometry is the only source
            log.debug("tf2_msgs is not installed: the pose comes from odometry only")
            return
        parent, child = self.config.tf_frames
        latest = self.topics.setdefault("tf", _Latest())

        def callback(message: Any) -> None:
            for transform in message.transforms:
                if transform.header.frame_id.lstrip("/") == parent \
                        and transform.child_frame_id.lstrip("/") == child:
                    with self.lock:
                        latest.put(transform)

        self.node.create_subscription(TFMessage, self.config.tf_topic, callback, 100)

    def _subscribe(self, kind: Any, topic: str, key: str, qos: Any) -> None:
        latest = self.topics.setdefault(key, _Latest())

        def callback(message: Any) -> None:
            with self.lock:
                latest.put(message)

        self.node.create_subscription(kind, topic, callback, qos)

    def _on_sightings(self, message: Any) -> None:
        stamp, truth = truth_from_json(message.data)
        with self.lock:
            self.sightings[stamp] = truth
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
def _not_connected() -> RobotConnectionError:
    return RobotConnectionError("the ROS 2 robot is not connected: use `with robot:` or call "
                                "connect() first")


class Ros2Robot(Robot):
    """A ROS 2 robot: four views by turning in place, closed-loop motion on odometry."""

    name = "ros2"
    provides = frozenset({Capability.RGB})  # images; depth too when a depth topic is set

    def __init__(self, config: Ros2Config | None = None) -> None:
        self.config = config or Ros2Config()
        self.step_length = self.config.step_length
        # the simulator's truth comes per picture, in the order taken: kept sequential
        self.sensing = "sequential" if self.config.sim else self.config.sensing
        self.front = StepFront()  # the step's front while a pipelined capture faces away
        self.tuning = self.config.tuning()
        provided = {Capability.RGB}
        if self.config.sim:  # the simulator behind `sim serve` sends its truth on side topics
            provided.add(Capability.SIM_TRUTH)
        if self.config.depth_topic:
            provided.add(Capability.DEPTH)
        self.provides = frozenset(provided)
        self._link: Ros2Link | None = None
        self._guard: MotorGuard | None = None
        self.monitor = LinkMonitor(LINK_CHECK.format(topic=self.config.odom_topic),
                                   channel=self.config.cmd_vel_topic)
        self._closed = False
        self._layout: Layout | None = None
        #: where the pose comes from: "odom" (odometry) or "tf" (/tf without odometry)
        self.pose_source = "odom"
        self._origin = Pose(0.0, 0.0, 0.0)
        self._begin = time.monotonic()

    def connect(self) -> None:
        """Start the node, wait for odometry, and only then accept velocities."""
        if self._closed:
            raise RobotConnectionError("the ROS 2 robot was closed; build a new one")
        if self._link is not None:
            return
        self._link = Ros2Link(self.config)
        try:
            self._guard = MotorGuard(self._link.publish,
                                     SpeedLimits(self.config.max_linear,
                                                 self.config.max_angular),
                                     self.config.watchdog_timeout)
            self._origin = self._wait_for_odometry()
        except BaseException:
            self.close()
            raise
        self._begin = time.monotonic()

    @property
    def link(self) -> Ros2Link:
        if self._link is None:
            raise _not_connected()
        return self._link

    @property
    def guard(self) -> MotorGuard:
        if self._guard is None:
            raise _not_connected()
        return self._guard

    def _wait_for_odometry(self) -> Pose:
        """The first pose: from odometry, or, when none has come after a moment while /tf
        carries odom -> base_link, from /tf (and from then on)."""
        begin = time.monotonic()
        deadline = begin + self.config.connect_timeout
        grace = min(1.0, self.config.connect_timeout / 2)  # odometry is preferred
        while time.monotonic() < deadline:
            odom = self.link.latest("odom")
            if odom.message is not None:
                self._check_frames(odom.message)
                return self._ros_pose(odom.message)
            tf = self.link.latest("tf")
            if tf.message is not None and time.monotonic() - begin > grace:
                self.pose_source = "tf"
                log.info("no odometry on %r: the pose comes from %s's %s -> %s",
                         self.config.odom_topic, self.config.tf_topic, *self.config.tf_frames)
                return self._ros_pose(tf.message)
            time.sleep(0.02)
        parent, child = self.config.tf_frames
        raise RobotConnectionError(
            f"no odometry on {self.config.odom_topic!r} (nor {parent} -> {child} on "
            f"{self.config.tf_topic}) within {self.config.connect_timeout:.0f} s: is the robot "
            "driver running, ROS_DOMAIN_ID the same on both sides, and the topic name right "
            "(`ros2 topic list`)?")

    @property
    def pose_topic(self) -> str:
        """What the pose is read from, for messages."""
        if self.pose_source == "tf":
            parent, child = self.config.tf_frames
            return f"{parent} -> {child} on {self.config.tf_topic}"
        return f"odometry on {self.config.odom_topic!r}"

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
        """The pose in a nav_msgs/Odometry or a geometry_msgs/TransformStamped."""
        if hasattr(message, "transform"):
            t = message.transform
            return pose_from_ros(t.translation.x, t.translation.y, yaw_of(t.rotation))
        p = message.pose.pose
        return pose_from_ros(p.position.x, p.position.y, yaw_of(p.orientation))

    # the Chassis protocol of the closed loops
    def command(self, linear: float, angular: float) -> None:
        guard = self.guard
        if linear == 0.0 and angular == 0.0:
            self.stop()  # zero always goes out, whatever the odometry says
            return
        self.pose()  # refuse to drive blind
        guard.command(linear, angular)

    def pose(self) -> Pose:
        odom = self.link.latest(self.pose_source)
        self.monitor.raise_if_lost()
        try:
            require_fresh(odom.time, self.config.topic_timeout, self.pose_topic)
        except RobotConnectionError as error:
            raise self.monitor.lost(error, self._guard) from error
        return self._ros_pose(odom.message).relative_to(self._origin)

    # ---------------------------------------------------------------------- sensing
    def _fresh_image(self, after: float, key: str = "image") -> Any:
        """The first image (``key`` "depth": depth image) that arrived after ``after``
        (monotonic): taken with the robot still, not one queued during the turn."""
        topic, qos = ((self.config.depth_topic, self.config.depth_qos) if key == "depth"
                      else (self.config.image_topic, self.config.image_qos))
        deadline = after + self.config.topic_timeout + 0.5
        while True:
            image = self.link.latest(key)
            if image.time is not None and image.time > after:
                return image.message
            if time.monotonic() > deadline:
                raise self.monitor.lost(
                    f"the camera went silent: no {'depth ' if key == 'depth' else ''}image on "
                    f"{topic!r} for {time.monotonic() - after:.1f} s (QoS {qos})",
                    self._guard)
            time.sleep(0.005)

    def fresh_depth(self, after: float) -> np.ndarray | None:
        """The first depth image after ``after``, in metres (None without a depth topic)."""
        if not self.config.depth_topic:
            return None
        return depth_to_metres(self._fresh_image(after, "depth"))

    def _truth_for(self, message: Any) -> ViewTruth | None:
        """The simulator's truth about one image (it is published just before the image)."""
        stamp = stamp_of(message.header.stamp)
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            with self.link.lock:
                found = self.link.sightings.get(stamp)
            if found is not None:
                return found
            time.sleep(0.005)
        log.warning("no simulator truth for the image at %s", stamp)
        return None

    def _grab_with_truth(self) -> tuple[Any, ViewTruth]:
        """A fresh image and its truth; never an image whose truth went missing, which the
        perceiver would read as "nothing there"."""
        for _ in range(TRUTH_ATTEMPTS):
            message = self._fresh_image(time.monotonic())
            truth = self._truth_for(message)
            if truth is not None:
                return message, truth
        self.stop()
        raise RobotConnectionError(
            f"the simulator sent no truth ({SIM_SIGHTINGS}) for {TRUTH_ATTEMPTS} images in a "
            "row: is the robot served by `brainnav sim serve --ros2`? (without it, leave "
            "--sim-topics off and use a perceiver that looks at images)")

    def capture_views(self, on_view: ViewSink, known: Observation | None = None
                      ) -> Observation:
        if self.sensing == "sequential":
            return super().capture_views(on_view, known)

        def grab(direction: Direction, heading: float) -> View:
            still = time.monotonic()
            return View(direction=direction, heading=heading,
                        rgb=image_to_rgb(self._fresh_image(still)),
                        depth=self.fresh_depth(still))

        views, pose = capture_pipelined(self, grab, self.tuning, on_view, known, self.front)
        return Observation(views=views, pose=pose, time=time.monotonic() - self._begin)

    def capture(self) -> Observation:
        if self.front.heading is not None:  # facing away from the front: turn from there
            return self.capture_views(lambda view: None)
        truths: list[ViewTruth] = []

        def grab(direction: Direction, heading: float) -> View:
            still = time.monotonic()
            if self.config.sim:
                message, truth = self._grab_with_truth()
                truths.append(truth)
            else:
                message = self._fresh_image(still)
            return View(direction=direction, heading=heading, rgb=image_to_rgb(message),
                        depth=self.fresh_depth(still))

        views, pose = capture_turning(self, grab, self.tuning)
        truth = SimTruth(views=tuple(truths)) if self.config.sim else None
        return Observation(views=views, pose=pose, time=time.monotonic() - self._begin,
                           truth=truth)

    def while_waiting(self) -> None:
        if self.config.face_front == "while-waiting":
            self.front.face(self, self.tuning)

    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        truth = self.ground_truth if self.config.truth_topic else None
        return execute_macro(self, action, distance, self.step_length, self.tuning, truth,
                             front=self.front.take(action))

    def stop(self) -> None:
        """Zero velocity; never raises (a failure is reported once, by ``monitor``)."""
        if self._guard is not None and not self._guard.closed:  # before connect(): at rest
            self.monitor.stopped(self._guard.halt())

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if self._guard is not None and not self._guard.closed:
                self.monitor.closed(self._guard.close())
                time.sleep(0.05)  # let the zero velocity leave before the node goes
        finally:
            if self._link is not None:
                self._link.close()

    # ------------------------------------------------------------------- evaluation
    def ground_truth(self) -> Pose | None:
        if not self.config.truth_topic:
            return None
        truth = self.link.latest("truth")
        # right after connecting the first true pose may still be on its way (its own topic)
        deadline = time.monotonic() + self.config.topic_timeout
        while truth.message is None and time.monotonic() < deadline:
            time.sleep(0.01)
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
        """Messages per second seen so far on odometry (or /tf) and the camera (and depth)."""
        keys = [self.pose_source, "image"] + (["depth"] if self.config.depth_topic else [])
        return {key: self.link.latest(key).rate() for key in keys}
