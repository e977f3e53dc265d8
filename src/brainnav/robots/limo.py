"""The AgileX Limo Pro driven directly over its serial port.

``pylimo`` speaks the same protocol but cannot be used as shipped: it opens the port in its
constructor and starts a non-daemon thread that busy-loops forever, so a process using it
never exits. :class:`LimoDriver` is a small replacement built on
:mod:`brainnav.robots.limo_protocol` (whose frames the tests check against pylimo's): a daemon
reader thread, partial-frame resynchronisation, feedback timestamps, and a clean close.

Conventions: the chassis speaks ROS units (m/s, rad/s counter-clockwise, IMU yaw
counter-clockwise in degrees); the robot reports BrainNav poses (heading clockwise, 0 = the
facing when the robot connected).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from dataclasses import dataclass
from typing import Any, Literal

from brainnav.errors import (
    ChassisStateError,
    InvalidValue,
    MissingDependencyError,
    RobotConnectionError,
    RobotError,
    RobotPortError,
)
from brainnav.interfaces.robot import FaceFront, SensingMode, ViewSink
from brainnav.robots import limo_protocol as proto
from brainnav.robots.base import Capability, Robot
from brainnav.robots.camera import Camera, open_camera
from brainnav.robots.guard_process import GuardProcess, GuardSpec
from brainnav.robots.safety import (
    LinkMonitor,
    MotorGuard,
    RobotSettings,
    SilenceCheck,
    SpeedLimits,
    capture_turning,
    execute_macro,
)
from brainnav.robots.views import StepFront, capture_pipelined
from brainnav.signals import wait
from brainnav.types import Direction, MacroAction, MotionResult, Observation, Pose, View

log = logging.getLogger(__name__)

DEFAULT_PORT = "/dev/ttyTHS1"  # the Jetson's UART wired to the chassis
DEFAULT_BAUD = 460800
WHEEL_TRACK = 0.172  # metres between left and right wheels (pylimo's value)
#: Seconds after command mode is enabled before the chassis' state frame is trusted to show
#: it (the firmware switches modes between two state frames).
MODE_SETTLE = 0.15
#: What to check when the serial link drops (the end of a LinkLostError's message).
LINK_CHECK = ("the serial cable and the port {port}, that the chassis is switched on and "
              "charged, and that no other program holds the port (AgileX's limo_base driver)")


@dataclass(frozen=True)
class LimoConfig(RobotSettings):
    port: str = DEFAULT_PORT
    baud: int = DEFAULT_BAUD
    camera: str | int | None = 0  # index, device path, or "synthetic"
    width: int = 640
    height: int = 480
    step_length: float = 0.5  # metres per forward move
    linear_speed: float = 0.3  # m/s cruising
    angular_speed: float = 1.0  # rad/s cruising
    max_linear: float = 0.6  # m/s: hard clamp on anything sent
    max_angular: float = 2.0  # rad/s (pylimo clamps at 2.47)
    turn_tolerance: float = 0.5  # degrees
    move_tolerance: float = 0.005  # metres
    watchdog_timeout: float = 0.5  # s without a command while moving: motors to zero
    #: s without chassis feedback while the motors move: stopped, connection lost (0.3 m at
    #: 1 m/s would go by in the old 1 s; the chassis streams odometry far faster)
    feedback_timeout: float = 0.1
    idle_feedback_timeout: float = 1.0  # s without feedback at rest: connection lost
    connect_timeout: float = 2.0  # s to wait for the first feedback and state
    #: the motion guard process (brainnav.robots.guard_process): zero velocity when
    #: BrainNav's process dies (SIGKILL too) or stalls this long while the robot moves
    guard_process: bool = True
    guard_timeout: float = 1.0
    yaw_source: Literal["imu", "wheels"] = "imu"
    imu_yaw_sign: float = 1.0  # +1: the IMU yaw is counter-clockwise positive (REP 103)
    wheel_track: float = WHEEL_TRACK
    odometry_scale: float = 0.001  # metres per wheel odometry unit (millimetres)
    # the limits every motion stays within (see RobotSettings.check_limits)
    max_step_length: float = 2.0  # metres
    max_turn: float = 360.0  # degrees in one turn
    top_linear: float = 1.0  # m/s: the Limo Pro's top speed
    top_angular: float = 2.5  # rad/s: the chassis clamps at 2.47
    time_margin: float = 3.0  # a motion may take 3x its time at cruising speed ...
    time_slack: float = 4.0  # ... plus 4 s, then it is stopped and reported
    #: pipelined: each view is perceived while the robot turns to the next, the robot keeps
    #: facing the last view, and views are reused while it has not moved (docs/robots.md)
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
        if self.yaw_source not in ("imu", "wheels"):
            raise InvalidValue("yaw_source", "yaw_source is imu or wheels")
        if self.imu_yaw_sign not in (1.0, -1.0):
            raise InvalidValue("imu_yaw_sign", "imu_yaw_sign is 1 or -1")
        self.check_limits()


@dataclass
class _Odometer:
    """Integrates wheel odometry into a pose; the heading comes from the IMU or the wheels."""

    config: LimoConfig
    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0  # clockwise degrees from the facing at connection
    _wheels: tuple[int, int] | None = None
    _yaw0: float | None = None
    _yaw_last: float = 0.0
    _yaw_turned: float = 0.0  # unwrapped counter-clockwise degrees since connection

    def on_imu(self, yaw: float) -> None:
        yaw *= self.config.imu_yaw_sign
        if self._yaw0 is None:
            self._yaw0 = self._yaw_last = yaw
        step = (yaw - self._yaw_last + 180.0) % 360.0 - 180.0  # the IMU wraps at +-180
        self._yaw_last = yaw
        self._yaw_turned += step
        if self.config.yaw_source == "imu":
            self.heading = -self._yaw_turned

    def on_wheels(self, left: int, right: int) -> None:
        if self._wheels is None:
            self._wheels = (left, right)
            return
        scale = self.config.odometry_scale
        dl, dr = (left - self._wheels[0]) * scale, (right - self._wheels[1]) * scale
        self._wheels = (left, right)
        before = self.heading
        if self.config.yaw_source == "wheels":
            self.heading -= math.degrees((dr - dl) / self.config.wheel_track)
        mid = math.radians((before + self.heading) / 2)  # the arc's mean heading
        distance = (dl + dr) / 2
        self.x += distance * math.sin(mid)
        self.y += distance * math.cos(mid)

    @property
    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.heading)


class LimoDriver:
    """The chassis over serial: a reader thread keeps the latest feedback with timestamps."""

    def __init__(self, config: LimoConfig) -> None:
        self.config = config
        self._serial: Any = None
        self._parser = proto.FrameParser()
        self._odometer = _Odometer(config)
        self._lock = threading.Lock()
        self._closing = threading.Event()
        self._reader: threading.Thread | None = None
        self.error: str | None = None
        self.system: proto.SystemState | None = None
        self.system_time: float | None = None  # monotonic time of the last state frame
        self.motion: proto.MotionState | None = None
        self.last_feedback: float | None = None
        self._silence = SilenceCheck()
        self.counts: dict[str, int] = {"odometry": 0, "imu": 0, "system": 0, "motion": 0}
        self._warned: tuple[str, ...] = ()  # the warning bits last logged

    def open(self) -> None:
        try:
            import serial
        except ImportError as error:
            raise MissingDependencyError("pyserial", "limo") from error
        try:
            self._serial = serial.Serial(self.config.port, self.config.baud, timeout=0.05)
        except (serial.SerialException, OSError) as error:
            raise RobotPortError(
                f"--port {self.config.port}: cannot open the Limo serial port: {error} (does "
                "the device exist? is the user in the dialout group? is the limo_base ROS "
                "driver holding the port?); nothing was enabled"
            ) from None
        self._reader = threading.Thread(target=self._read_loop, name="limo-serial",
                                        daemon=True)
        self._reader.start()
        self._write(proto.enable_command_mode())
        self._wait_for_feedback()

    def _wait_for_feedback(self) -> None:
        """Odometry, and a state frame sent after command mode was enabled; then the state
        must allow driving (ChassisStateError naming it: an E-stop, the remote control, the
        Ackermann mode, a fault), all before anything can move."""
        enabled = time.monotonic()
        deadline = enabled + self.config.connect_timeout
        try:
            while time.monotonic() < deadline and not self.error:
                system, since = self.system, self.system_time
                if (self.counts["odometry"] and system is not None and since is not None
                        and since >= enabled + MODE_SETTLE and system.problem() is None):
                    return
                wait(0.01)
            refusal = self._refusal()
        except BaseException:
            self.close()
            raise
        self.close()
        raise refusal

    def _refusal(self) -> RobotError:
        """Why the connection is refused, once the wait for a state to drive in ran out."""
        port = self.config.port
        if self.error or not self.counts["odometry"]:
            return RobotConnectionError(
                self.error or f"no odometry from the Limo chassis on {port} within "
                f"{self.config.connect_timeout:.1f} s: is it switched on and the port right?")
        if self.system is None:
            return RobotConnectionError(
                f"no state frame (0x211) from the Limo chassis on {port} within "
                f"{self.config.connect_timeout:.1f} s, though odometry came: BrainNav cannot "
                "tell whether it is E-stopped or held by the remote control; check its "
                "firmware with `brainnav robot check --robot limo`")
        problem = self.system.problem()
        return ChassisStateError(f"{problem}; nothing was moved" if problem else
                                 f"the Limo on {port} did not confirm command mode")

    def _read_loop(self) -> None:
        while not self._closing.is_set():
            try:
                chunk = self._serial.read(max(1, self._serial.in_waiting))
            except Exception as error:  # pyserial raises SerialException or OSError (EIO)
                if not self._closing.is_set():  # the robot reports it, once, on its next use
                    self.error = f"the Limo serial link {self.config.port} failed: {error}"
                    log.info("%s", self.error)
                return
            for message_id, data in self._parser.feed(chunk):
                self._apply(message_id, data)

    def _apply(self, message_id: int, data: bytes) -> None:
        feedback = proto.decode(message_id, data)
        if feedback is None:
            return
        with self._lock:
            self.last_feedback = time.monotonic()
            if isinstance(feedback, proto.WheelOdometry):
                self._odometer.on_wheels(feedback.left, feedback.right)
                self.counts["odometry"] += 1
            elif isinstance(feedback, proto.ImuEuler):
                self._odometer.on_imu(feedback.yaw)
                self.counts["imu"] += 1
            elif isinstance(feedback, proto.SystemState):
                self.system, self.system_time = feedback, self.last_feedback
                self.counts["system"] += 1
                self._warn(feedback)
            else:
                self.motion = feedback
                self.counts["motion"] += 1

    def _write(self, frame: bytes) -> None:
        if self._serial is None:
            raise RobotConnectionError("the Limo serial port is not open")
        try:
            self._serial.write(frame)
            self._serial.flush()
        except Exception as error:
            self.error = f"cannot write to the Limo serial link {self.config.port}: {error}"
            raise RobotConnectionError(self.error) from error

    def _warn(self, system: proto.SystemState) -> None:
        """Log the warning bits (a low battery, ...) when they change; they stop nothing."""
        warnings = tuple(system.warnings)
        if warnings != self._warned:
            self._warned = warnings
            if warnings:
                log.warning("the Limo chassis reports: %s", ", ".join(warnings))

    def send_motion(self, linear: float, angular: float) -> None:
        self._write(proto.motion_command(linear, angular))

    def check(self, moving: bool = False) -> None:
        """Raise RobotConnectionError when the link failed or the feedback went silent:
        ``feedback_timeout`` while the motors move, ``idle_feedback_timeout`` at rest."""
        if self.error:
            raise RobotConnectionError(self.error)
        timeout = self.config.feedback_timeout if moving else self.config.idle_feedback_timeout
        self._silence(lambda: self.last_feedback, timeout, "Limo chassis feedback")

    def state_problem(self) -> str | None:
        """Why the chassis' latest state forbids driving (an E-stop, ...), or None."""
        system = self.system
        return system.problem() if system is not None else None

    @property
    def pose(self) -> Pose:
        with self._lock:
            return self._odometer.pose

    def close(self) -> None:
        self._closing.set()
        if self._reader is not None and self._reader is not threading.current_thread():
            self._reader.join(timeout=1.0)
        if self._serial is not None:
            try:
                self._serial.close()
            except Exception:  # closing a port whose device vanished
                log.debug("closing the serial port failed", exc_info=True)


def _not_connected() -> RobotConnectionError:
    return RobotConnectionError("the Limo is not connected: use `with robot:` or call "
                                "connect() first")


class LimoRobot(Robot):
    """A Limo Pro: serial chassis, UVC camera, four views by turning in place.

    Building one opens nothing. :meth:`connect` (``with robot:``) opens the camera, then the
    serial port, and only then puts the chassis in command mode, which is what lets its motors
    move: an agent refused at composition, or a camera that is not there, never enables them.
    A chassis whose state forbids driving (E-stop, remote control, Ackermann mode, a fault) is
    refused there, by name; then the motion guard process starts, before the first motion.
    While connected, every pose and motion command checks the link and the state: a change
    ends the episode with :class:`~brainnav.errors.ChassisStateError`, never as an obstacle.
    """

    name = "limo"
    provides = frozenset({Capability.RGB})  # the DaBai's depth stream is not read yet

    def __init__(self, config: LimoConfig | None = None, camera: Camera | None = None) -> None:
        self.config = config or LimoConfig()
        self.step_length = self.config.step_length
        self.sensing = self.config.sensing
        self.tuning = self.config.tuning()
        self.front = StepFront()  # the step's front while a pipelined capture faces away
        self.driver = LimoDriver(self.config)
        self._camera = camera
        self._guard: MotorGuard | None = None
        self.monitor = LinkMonitor(LINK_CHECK.format(port=self.config.port))
        self._state_error: ChassisStateError | None = None  # the first, raised again after
        self._connected = False
        self._closed = False
        self._begin = time.monotonic()

    def connect(self) -> None:
        if self._closed:
            raise RobotConnectionError("the Limo was closed; build a new one")
        if self._connected:
            return
        try:
            if self._camera is None:
                self._camera = open_camera(self.config.camera, self.config.width,
                                           self.config.height)
            self.driver.open()  # command mode: from here on the chassis obeys velocities
            self._connected = True
            outside = GuardProcess.start(self._guard_spec()) if self.config.guard_process \
                else None
            self._guard = MotorGuard(self.driver.send_motion,
                                     SpeedLimits(self.config.max_linear,
                                                 self.config.max_angular),
                                     self.config.watchdog_timeout, outside=outside)
        except BaseException:
            self.close()
            raise
        self._begin = time.monotonic()

    def _guard_spec(self) -> GuardSpec:
        """The guard process's way to the motors: its own handle of the serial port."""
        port = self.config.port
        return GuardSpec("serial", {"port": port, "frame": proto.motion_command(0, 0).hex()},
                         self.config.guard_timeout, label=f"the Limo on {port}")

    @property
    def guard(self) -> MotorGuard:
        if self._guard is None:
            raise _not_connected()
        return self._guard

    @property
    def camera(self) -> Camera:
        if not self._connected or self._camera is None:
            raise _not_connected()
        return self._camera

    # the Chassis protocol of the closed loops
    def command(self, linear: float, angular: float) -> None:
        guard = self.guard
        if linear == 0.0 and angular == 0.0:
            self.stop()  # zero always goes out, whatever the feedback says
            return
        self._check_link(moving=True)  # never drive blind
        try:
            guard.command(linear, angular)
        except RobotConnectionError as error:
            raise self.monitor.lost(error, guard) from error

    def pose(self) -> Pose:
        if not self._connected:
            raise _not_connected()
        self._check_link(moving=self._guard is not None and self._guard.moving)
        return self.driver.pose

    def _check_link(self, moving: bool = False) -> None:
        """Raise one LinkLostError (zero velocity tried first) when the link dropped, and one
        ChassisStateError (zero velocity sent) when the chassis' state forbids driving."""
        self.monitor.raise_if_lost()
        try:
            self.driver.check(moving)
        except RobotConnectionError as error:
            raise self.monitor.lost(error, self._guard) from error
        if self._state_error is not None:
            raise self._state_error
        problem = self.driver.state_problem()
        if problem is not None:
            failure = self._guard.halt() if self._guard is not None else None
            zero = (f"zero velocity could NOT be sent ({failure})" if failure
                    else "zero velocity was sent")
            self._state_error = ChassisStateError(
                f"the chassis state changed while BrainNav drove it: {problem}. BrainNav "
                f"stopped; {zero}")
            raise self._state_error

    @property
    def battery_voltage(self) -> float | None:
        system = self.driver.system
        return system.battery_voltage if system else None

    def _grab(self, direction: Direction, heading: float) -> View:
        return View(direction=direction, heading=heading, rgb=self.camera.read())

    def capture(self) -> Observation:
        if self.front.heading is not None:  # facing away from the front: turn from there
            return self.capture_views(lambda view: None)
        views, pose = capture_turning(self, self._grab, self.tuning)
        return Observation(views=views, pose=pose, time=time.monotonic() - self._begin)

    def capture_views(self, on_view: ViewSink, known: Observation | None = None
                      ) -> Observation:
        if self.sensing == "sequential":
            return super().capture_views(on_view, known)
        views, pose = capture_pipelined(self, self._grab, self.tuning, on_view, known,
                                        self.front)
        return Observation(views=views, pose=pose, time=time.monotonic() - self._begin)

    def while_waiting(self) -> None:
        if self.config.face_front == "while-waiting":
            self.front.face(self, self.tuning)

    def execute(self, action: MacroAction, distance: float | None = None) -> MotionResult:
        return execute_macro(self, action, distance, self.step_length, self.tuning,
                             front=self.front.take(action))

    def stop(self) -> None:
        """Zero velocity; never raises (a dead link is reported once, by ``monitor``)."""
        if self._guard is None or self._guard.closed:  # not connected, or closed: at rest
            return
        self.monitor.stopped(self._guard.halt())

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._guard is not None and not self._guard.closed:
            self.monitor.closed(self._guard.close())
        if self._camera is not None:
            self._camera.close()
        self.driver.close()

    def environment_signature(self) -> str:
        return f"limo:{self.config.port}"
