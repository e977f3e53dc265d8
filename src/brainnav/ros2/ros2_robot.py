"""Any ROS 2 robot: ``/cmd_vel`` out, odometry and a camera image in, through rclpy.

rclpy (``pip install 'brainnav[ros2]'``, ROS 2 from PyPI) is imported when the robot is
created, never at import. The node spins on a daemon thread in its own rclpy context, so the
agent's thread only reads the latest messages and publishes velocities.

Building the robot opens nothing; :meth:`Ros2Robot.connect` (``with robot:``) starts the node
(:mod:`brainnav.ros2.link`; settings in :mod:`brainnav.ros2.robot_config`) and waits
for odometry, or, when the odometry topic stays silent, for ``odom`` -> ``base_link`` on
``/tf``, which is then the pose's source. Frames and message conversions are in
:mod:`brainnav.ros2.messages`; poses are anchored at the pose the robot had when it connected.

A real robot's observations carry colour images (``provides`` RGB) and, with ``depth_topic``
set (an RGB-D camera such as the Limo Pro's Orbbec DaBai: ``/camera/depth/image_raw``, 32FC1
metres or 16UC1 millimetres, see :mod:`brainnav.ros2.depth_image`), a depth image per view
(DEPTH). Against
``brainnav sim serve --ros2`` with ``sim=True`` the robot also reads the simulator's side
topics: the ground-truth pose (for evaluation only), the scene name (so the runner can resolve
the task's goals from ``layout``) and the truth about each image (objects in view, free
distance), which it hands on apart from the views, in ``Observation.truth``, so the offline
ground-truth perceiver works; such a robot also provides SIM_TRUTH.
"""

from __future__ import annotations

import logging
import time
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TYPE_CHECKING, Any

import numpy as np

from brainnav.errors import BrainNavError, RobotConnectionError
from brainnav.interfaces.robot import ViewSink
from brainnav.robots.base import Capability, Robot
from brainnav.robots.guard_process import READY_TIMEOUT, GuardProcess, GuardSpec
from brainnav.robots.safety import (
    LinkMonitor,
    MotorGuard,
    SilenceCheck,
    SpeedLimits,
    capture_turning,
    execute_macro,
)
from brainnav.robots.views import StepFront, capture_pipelined
from brainnav.ros2.depth_image import depth_to_metres
from brainnav.ros2.link import CLOCK_TOLERANCE, Ros2Link
from brainnav.ros2.messages import (
    SIM_GROUND_TRUTH,
    SIM_SCENE,
    SIM_SIGHTINGS,
    image_to_rgb,
    pose_from_ros,
    ros_from_pose,
    scene_pose_from_enu,
    stamp_of,
    yaw_of,
)
from brainnav.ros2.robot_config import Ros2Config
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
    from brainnav.scene.layout import Layout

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



#: Starts motion guard processes while connect() waits for odometry.
_STARTER = ThreadPoolExecutor(max_workers=2, thread_name_prefix="brainnav-guard-start")


def _close_when_started(starting: Future[GuardProcess]) -> None:
    """End a guard whose robot did not connect (now, or when it has started)."""
    def close(done: Future[GuardProcess]) -> None:
        if not done.cancelled() and done.exception() is None:
            done.result().close()

    starting.add_done_callback(close)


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
        self._nav2: Any = None  # brainnav.ros2.nav2.Nav2Client, made on first use
        self._guard: MotorGuard | None = None
        self.monitor = LinkMonitor(LINK_CHECK.format(topic=self.config.odom_topic),
                                   channel=self.config.cmd_vel_topic)
        self._closed = False
        self._layout: Layout | None = None
        #: where the pose comes from: "odom" (odometry) or "tf" (/tf without odometry)
        self.pose_source = "odom"
        self._silence = SilenceCheck()
        self._origin = Pose(0.0, 0.0, 0.0)
        self._begin = time.monotonic()

    def connect(self) -> None:
        """Start the node, wait for odometry, check the velocity topic's type, and only then
        accept velocities, once the motion guard process (started meanwhile: its interpreter,
        rclpy and its discovery take a second or more) is ready."""
        if self._closed:
            raise RobotConnectionError("the ROS 2 robot was closed; build a new one")
        if self._link is not None:
            return
        self._link = Ros2Link(self.config)
        starting: Future[GuardProcess] | None = None
        outside: GuardProcess | None = None
        try:
            if self.config.guard_process:
                spec = self._guard_spec()
                # its own start (an interpreter, rclpy) and then the controller's match
                starting = _STARTER.submit(GuardProcess.start, spec,
                                           READY_TIMEOUT + spec.options["match_timeout"])
            self._origin = self._wait_for_odometry()
            self._check_cmd_vel()
            outside = starting.result() if starting is not None else None
            self._guard = MotorGuard(self._link.publish,
                                     SpeedLimits(self.config.max_linear,
                                                 self.config.max_angular),
                                     self.config.watchdog_timeout, outside=outside)
        except BaseException:
            if starting is not None and self._guard is None:
                _close_when_started(starting)
            self.close()
            raise
        self._begin = time.monotonic()

    def _guard_spec(self) -> GuardSpec:
        """The guard process's way to the motors: a publisher of its own on the velocity
        topic, of the type and frame BrainNav sends (brainnav.ros2.guard)."""
        from brainnav.ros2.guard import NODE_SUFFIX

        cfg = self.config
        topic = self.link.ros.resolve(cfg.cmd_vel_topic)
        return GuardSpec("brainnav.ros2.guard:velocity_zero",
                         {"topic": topic, "type": cfg.cmd_vel_type, "frame": cfg.cmd_vel_frame,
                          "node_name": cfg.node_name + NODE_SUFFIX,
                          "domain_id": cfg.domain_id,
                          "match_timeout": min(cfg.connect_timeout, 5.0)},
                         cfg.guard_timeout, label=f"the ROS 2 robot on {topic}")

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
        nor_tf = f" (nor {parent} -> {child} on {self.config.tf_topic})" if self.config.use_tf \
            else ""
        raise RobotConnectionError(
            f"no odometry on {self.config.odom_topic!r}{nor_tf} within "
            f"{self.config.connect_timeout:.0f} s: is the robot driver running, ROS_DOMAIN_ID "
            "the same on both sides, and the topic name right (`ros2 topic list`)?")

    def _check_cmd_vel(self) -> None:
        """Refuse a velocity topic whose subscribers all take the other Twist type: nothing
        would move, and every motion would read as blocked."""
        from brainnav.ros2.graph import cmd_vel_mismatch

        problem = cmd_vel_mismatch(self.link.node, self.config)
        if problem is not None:
            raise RobotConnectionError(problem)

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
        self.monitor.raise_if_lost()
        try:
            self._silence(lambda: self.link.latest(self.pose_source).time,
                          self.config.topic_timeout, self.pose_topic)
        except RobotConnectionError as error:
            raise self.monitor.lost(f"{error}{self._errors_on(self.pose_source)}",
                                    self._guard) from error
        odom = self.link.latest(self.pose_source)
        return self._ros_pose(odom.message).relative_to(self._origin)

    def _errors_on(self, key: str) -> str:
        """"; its messages made ..." when the callbacks of ``key``'s topic raised: the cause
        of a silence that is not the robot's."""
        error = self.link.error_of(key)
        return f"; {error.describe()}" if error is not None else ""

    # ---------------------------------------------------------------------- sensing
    def _fresh_image(self, after: float, key: str = "image") -> Any:
        """The first image (``key`` "depth": depth image) that arrived after ``after``
        (monotonic): taken with the robot still, not one queued during the turn."""
        topic, qos = ((self.config.depth_topic, self.config.depth_qos) if key == "depth"
                      else (self.config.image_topic, self.config.image_qos))
        deadline = after + self.config.topic_timeout + 0.5
        while True:
            image = self.link.latest(key)
            # taken (by its stamp) after the robot came still, not only arrived after it
            if image.taken is not None and image.taken > after:
                return image.message
            if time.monotonic() > deadline:
                what = "depth image" if key == "depth" else "image"
                if image.time is not None and image.time > after:  # came, but taken before
                    age = image.time - (image.taken or image.time)
                    raise self.monitor.lost(
                        f"the camera's {what}s on {topic!r} are {age:.1f} s old by their "
                        "stamps (the driver's queue, or a clock that differs: `brainnav "
                        "robot check --robot ros2` says)", self._guard)
                raise self.monitor.lost(
                    f"the camera went silent: no {what} on {topic!r} for "
                    f"{time.monotonic() - after:.1f} s (QoS {qos}){self._errors_on(key)}",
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
        if self.config.motion == "nav2":  # a NavigateToPose goal instead of our own loop
            from brainnav.ros2.nav2 import execute_nav2

            return execute_nav2(self, self.nav2, action, distance, self.step_length,
                                self.tuning, self._origin, truth, front=self.front.take(action))
        return execute_macro(self, action, distance, self.step_length, self.tuning, truth,
                             front=self.front.take(action))

    @property
    def nav2(self) -> Any:
        """The NavigateToPose client of ``motion = "nav2"`` (brainnav.ros2.nav2)."""
        if self._nav2 is None:
            from brainnav.ros2.nav2 import Nav2Client, map_pose_reader
            from brainnav.ros2.nav2_action import import_navigate_to_pose

            cfg, ros = self.config, self.link.ros
            self._nav2 = Nav2Client(ros.node, cfg.nav2_action, cfg.nav2_frame,
                                    cfg.nav2_behavior_tree, cfg.nav2_server_timeout,
                                    map_pose_reader(ros, cfg.nav2_pose_topic, cfg.sim,
                                                    latched=cfg.nav2_pose_latched)
                                    if cfg.nav2_frame == "map" else None,
                                    action_type=import_navigate_to_pose(cfg.nav2_distro),
                                    guard=ros.guarded)
        return self._nav2

    def stop(self) -> None:
        """Zero velocity; never raises (a failure is reported once, by ``monitor``)."""
        if self._nav2 is not None:  # a safety stop cancels Nav2's goal too
            self._nav2.cancel("the robot was stopped")
        if self._guard is not None and not self._guard.closed:  # before connect(): at rest
            self.monitor.stopped(self._guard.halt())

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if self._nav2 is not None:
                self._nav2.destroy()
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
            from brainnav.scene.layout import resolve
            from brainnav.scene.loader import load_scene

            self._layout = resolve(load_scene(name))
        return self._layout

    def environment_signature(self) -> str:
        scene = self.scene_name
        return f"ros2:sim:{scene}" if scene else f"ros2:{self.config.odom_topic}"

    def check_report(self) -> list[str]:
        """What ``brainnav robot check`` says of the ROS 2 side: the type and QoS the velocity
        controller takes, each subscription's publishers and mismatches, the robot's clock
        against ours, the callbacks that raised, and Nav2's layout with ``motion = nav2``."""
        from brainnav.ros2.graph import cmd_vel_finding, subscription_findings
        from brainnav.ros2.link import Subscribed, describe_offset, qos_profile

        link, cfg = self.link, self.config
        lines = [f"cmd_vel:   {cmd_vel_finding(link.node, cfg, link.cmd_vel.qos_profile).line()}"]
        subscribed = list(link.subscribed)
        if cfg.motion == "nav2" and cfg.nav2_frame == "map" and not cfg.sim:
            subscribed.append(Subscribed(link.ros.resolve(cfg.nav2_pose_topic),
                                         "geometry_msgs/msg/PoseWithCovarianceStamped",
                                         qos_profile("reliable", 1, cfg.nav2_pose_latched)))
        lines += [f"qos:       {finding.line()}"
                  for finding in subscription_findings(link.node, subscribed)]
        offset = link.clock.offset
        lines.append("clock:     no stamps on the pose topic" if offset is None else
                     f"clock:     {describe_offset(offset)}" if abs(offset) > CLOCK_TOLERANCE
                     else f"clock:     agrees with the robot's stamps ({offset:+.3f} s, "
                     "transit included)")
        errors = link.errors()
        lines.append("callbacks: " + ("; ".join(e.describe() for e in errors) if errors
                                      else "no errors"))
        if cfg.motion == "nav2":
            lines.append(f"nav2:      {self._nav2_report()}")
        return lines

    def _nav2_report(self) -> str:
        from brainnav.ros2.nav2_action import (
            import_navigate_to_pose,
            layout_of,
            layout_problem,
            server_layouts,
        )

        cfg = self.config
        try:
            ours = layout_of(import_navigate_to_pose(cfg.nav2_distro))
        except BrainNavError as error:  # none to import, or another layout than the setting
            return f"MISMATCH: {error}"
        servers = server_layouts(self.link.node, cfg.nav2_action)
        if not servers:
            return f"no NavigateToPose server seen on {cfg.nav2_action!r} (ours: {ours} layout)"
        problem = layout_problem(self.link.node, cfg.nav2_action, import_navigate_to_pose())
        return f"MISMATCH: {problem}" if problem else (
            f"{', '.join(s.describe() for s in servers)}; ours: {ours} layout")

    def rates(self) -> dict[str, float]:
        """Messages per second seen so far on odometry (or /tf) and the camera (and depth)."""
        keys = [self.pose_source, "image"] + (["depth"] if self.config.depth_topic else [])
        return {key: self.link.latest(key).rate() for key in keys}
