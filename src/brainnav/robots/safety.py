"""Safety and closed-loop motion shared by every real robot.

Every velocity a real robot receives goes through a :class:`MotorGuard`: it clamps speeds,
feeds a :class:`Watchdog` that zeroes the motors when commands stop coming (a hung model call,
a crashed loop), tells the robot's motion guard process
(:class:`~brainnav.robots.guard_process.GuardProcess`, which outlives a SIGKILL) what it sent,
refuses to move once a signal asked the command to stop, and sends zero at interpreter exit.
A robot's settings carry its limits (:class:`RobotSettings`: step length, turn, speeds, time
budget) and refuse any value outside them before anything moves. The closed-loop turns and
moves below drive a :class:`Chassis` on its odometry within a time budget, stop with zero
velocity and raise when they overrun it or when the feedback goes silent, so no motion is ever
open-ended; their waits end at once when a signal asks for a stop. A :class:`LinkMonitor` turns
a dropped link into one :class:`~brainnav.errors.LinkLostError` that says whether the zero
velocity went out.
"""

from __future__ import annotations

import atexit
import logging
import math
import threading
import time
import weakref
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, Self

from brainnav.errors import (
    ConfigError,
    InvalidValue,
    LinkLostError,
    MotionOverrunError,
    RobotConnectionError,
    RobotError,
    UsageError,
)
from brainnav.signals import check, deferred, shielded, wait
from brainnav.types import (
    Direction,
    MacroAction,
    MotionResult,
    Pose,
    View,
    heading_difference,
    heading_vector,
    normalize_heading,
)

if TYPE_CHECKING:
    from brainnav.robots.guard_process import GuardProcess

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class SpeedLimits:
    """Largest speeds ever sent, whatever the caller asks for."""

    max_linear: float = 0.5  # m/s (the Limo Pro tops out at 1 m/s)
    max_angular: float = 1.5  # rad/s

    def __post_init__(self) -> None:
        if not (self.max_linear > 0 and self.max_angular > 0
                and math.isfinite(self.max_linear) and math.isfinite(self.max_angular)):
            raise UsageError("speed limits must be positive finite numbers")

    def clamp(self, linear: float, angular: float) -> tuple[float, float]:
        if not (math.isfinite(linear) and math.isfinite(angular)):
            return 0.0, 0.0  # a NaN from a controller must never reach the motors
        return (max(-self.max_linear, min(self.max_linear, linear)),
                max(-self.max_angular, min(self.max_angular, angular)))


class Watchdog:
    """Calls ``on_timeout`` once when :meth:`feed` has not been called for ``timeout`` s.

    It runs on a daemon thread so it never keeps the process alive. It only fires while
    ``armed`` (the motors were last told to move); a robot at rest needs no keep-alive.
    """

    def __init__(self, timeout: float, on_timeout: Callable[[], None]) -> None:
        if not (timeout > 0 and math.isfinite(timeout)):
            raise UsageError("the watchdog timeout must be a positive finite number")
        self.timeout = timeout
        self._on_timeout = on_timeout
        self._last = time.monotonic()
        self._armed = False
        self._lock = threading.Lock()
        self._done = threading.Event()
        self.fired = 0
        self._thread = threading.Thread(target=self._watch, name="brainnav-watchdog",
                                        daemon=True)
        self._thread.start()

    def feed(self, armed: bool) -> None:
        with self._lock:
            self._last = time.monotonic()
            self._armed = armed

    def _watch(self) -> None:
        while not self._done.wait(min(0.05, self.timeout / 4)):
            with self._lock:
                late = self._armed and time.monotonic() - self._last > self.timeout
                if late:
                    self._armed = False
            if late:
                self.fired += 1
                log.warning("no motion command for %.2f s: stopping the motors", self.timeout)
                try:
                    self._on_timeout()
                except Exception as error:  # the watchdog must survive a dead connection
                    log.error("the watchdog could not stop the motors: %s", error)

    def close(self) -> None:
        self._done.set()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)


class MotorGuard:
    """The only way velocities reach a real robot: clamp, watchdog, zero at exit.

    ``send(linear, angular)`` is the robot's raw command (m/s forward, rad/s
    counter-clockwise, as in a ROS Twist). ``outside`` is the robot's motion guard process:
    told of every command (before it goes out), checked before every motion, closed with
    this guard.
    """

    def __init__(self, send: Callable[[float, float], None], limits: SpeedLimits,
                 watchdog_timeout: float = 0.5, outside: GuardProcess | None = None) -> None:
        self._send = send
        self.limits = limits
        self.outside = outside
        self._lock = threading.Lock()
        self.last_command: tuple[float, float] = (0.0, 0.0)
        self.closed = False
        self.watchdog = Watchdog(watchdog_timeout, self._zero_from_watchdog)
        # a weak reference: the exit hook must not keep a forgotten robot alive
        ref = weakref.ref(self)
        self._exit_hook = lambda: _stop_at_exit(ref)
        atexit.register(self._exit_hook)

    def command(self, linear: float, angular: float) -> tuple[float, float]:
        """Send a clamped velocity; returns what was actually sent. A motion (not zero)
        raises SignalInterrupt instead once a signal asked the command to stop, and
        RobotError when the motion guard process is gone."""
        linear, angular = self.limits.clamp(linear, angular)
        moving = linear != 0.0 or angular != 0.0
        if moving:
            check()  # a stop was asked for: nothing moves any more
            if self.outside is not None:
                self.outside.check()
        # a signal's stop waits until the frame is out, never lands half way through it
        with deferred():
            with self._lock:
                if self.closed:
                    raise RobotError("the robot is closed; no more motion commands")
                if self.outside is not None:
                    self.outside.feed(moving)  # first: the guard knows before the motors do
                self._send(linear, angular)
                self.last_command = (linear, angular)
            self.watchdog.feed(armed=moving)
        return linear, angular

    @property
    def moving(self) -> bool:
        """Whether the motors were last told to move."""
        return self.last_command != (0.0, 0.0)

    def stop(self) -> None:
        """Zero velocity, always safe to call (also after close, where it does nothing)."""
        with shielded(), self._lock:
            if self.closed:
                return
            if self.outside is not None:
                self.outside.feed(False)
            try:
                self._send(0.0, 0.0)
            except Exception:
                if self.outside is not None:  # its own handle may still reach the motors
                    self.outside.stop_now()
                raise
            self.last_command = (0.0, 0.0)
        self.watchdog.feed(armed=False)

    def halt(self) -> str | None:
        """Zero velocity that never raises: None when it went out (or the guard is closed),
        else why it could not."""
        try:
            self.stop()
        except Exception as error:
            self.watchdog.feed(armed=False)  # a dead link: the watchdog would only fail again
            return str(error) or type(error).__name__
        return None

    def _zero_from_watchdog(self) -> None:
        self.stop()

    def close(self) -> str | None:
        """Stop, then refuse further commands. Idempotent and never raises: returns why the
        zero velocity could not be sent, None when it went out (or was sent before)."""
        if self.closed:
            return None
        failure = self.halt()
        with self._lock:
            self.closed = True
        self.watchdog.close()
        if self.outside is not None:  # after the zero: a clean end, nothing for it to do
            self.outside.close()
        atexit.unregister(self._exit_hook)
        return failure


def _stop_at_exit(ref: weakref.ref[MotorGuard]) -> None:
    guard = ref()
    if guard is not None and not guard.closed:
        failure = guard.close()
        if failure:  # at exit the connection may already be gone; nothing to raise to
            log.error("could not stop the motors at exit: %s", failure)


class LinkMonitor:
    """What a robot knows about its link: the first failure becomes one
    :class:`~brainnav.errors.LinkLostError` (zero velocity tried at once, its outcome in the
    message), raised to the caller; later stops over the dead link stay quiet instead of
    repeating it. A failure found only by a stop is said once, when the robot closes, unless
    it was raised by then.

    ``check`` says what to check ("the serial cable and ..."); ``channel`` where the zero
    velocity goes ("/cmd_vel")."""

    def __init__(self, check: str, channel: str = "") -> None:
        self.check, self.channel = check, channel
        self.error: LinkLostError | None = None
        self._told = False  # the error was raised (or logged): never say it twice

    def lost(self, cause: BaseException | str, guard: MotorGuard | None) -> LinkLostError:
        """The error to raise for a failure of the link (the first one, kept)."""
        if isinstance(cause, LinkLostError):
            return cause
        if self.error is None:
            failure = guard.halt() if guard is not None else None
            self.error = LinkLostError(str(cause), None if guard is None else failure is None,
                                       self.check, channel=self.channel,
                                       failure=failure or "")
        self._told = True
        return self.error

    def raise_if_lost(self) -> None:
        if self.error is not None:
            self._told = True
            raise self.error

    def stopped(self, failure: str | None) -> None:
        """The outcome of a zero velocity sent outside a motion (``stop()``)."""
        if failure is None:
            if self.error is not None and self.error.zero_sent is False:
                self.error.zero_sent = True  # the link came back for the zero: say so
        elif self.error is None:  # the link died while idle: this stop is what found out
            self.error = LinkLostError(failure, False, self.check, channel=self.channel)

    def closed(self, failure: str | None) -> None:
        """The outcome of the last zero velocity, at close: a loss nobody was told of is
        logged now, once."""
        self.stopped(failure)
        if self.error is not None and not self._told:
            self._told = True
            log.error("%s", self.error)


# -------------------------------------------------------------------- closed-loop motion
class Chassis(Protocol):
    """What closed-loop motion needs from a robot."""

    def command(self, linear: float, angular: float) -> None:
        """Velocity: m/s forward, rad/s counter-clockwise."""

    def pose(self) -> Pose:
        """Latest odometry pose (heading degrees, clockwise); raises when feedback is stale."""

    # A robot also has stop(): zero velocity that never raises, whatever its feedback says;
    # the loops end with it when it is there (see _halt).


@dataclass(frozen=True, slots=True)
class MotionTuning:
    """Speeds and tolerances of the closed loops."""

    linear_speed: float = 0.3  # m/s cruising
    angular_speed: float = 1.0  # rad/s cruising
    min_linear: float = 0.05  # m/s, slowest useful speed near the target
    min_angular: float = 0.25  # rad/s
    linear_decel: float = 1.0  # m/s^2: speed = sqrt(2 a remaining), to stop on the target
    angular_decel: float = 5.0  # rad/s^2
    heading_gain: float = 2.0  # 1/s, keeps a forward move straight
    move_tolerance: float = 0.005  # metres
    turn_tolerance: float = 0.5  # degrees
    period: float = 0.02  # s between control updates
    stall_time: float = 1.0  # s without progress while commanded: blocked
    settle_time: float = 0.1  # s at zero after a motion before the pose is read
    lead: float = 0.05  # s the robot keeps going after a command (latency, motor lag)
    max_turn: float = 360.0  # degrees: the largest single turn ever started
    max_step: float = 2.0  # metres: the largest single move ever started
    time_margin: float = 3.0  # a loop may take this many times its time at cruising speed
    time_slack: float = 4.0  # s, plus this (accelerating, braking, settling)


#: A closed loop that stops making progress this close to its target has arrived, not stalled.
SETTLE_BAND_DEGREES = 2.0
SETTLE_BAND_METRES = 0.02


#: The longest ``watchdog_timeout`` a robot accepts: beyond it the watchdog guards nothing.
MAX_WATCHDOG_TIMEOUT = 5.0


class RobotSettings:
    """Shared behaviour of the real robots' settings dataclasses: speeds, tolerances, and
    the limits every motion stays within. Each dataclass calls :meth:`check_limits` from its
    ``__post_init__``, so a value outside them is refused before anything is opened, with the
    setting (the command line's flag) and the limit named."""

    step_length: float
    linear_speed: float
    angular_speed: float
    max_linear: float
    max_angular: float
    turn_tolerance: float
    move_tolerance: float
    watchdog_timeout: float
    max_step_length: float  # metres: no step (--step-length) may be longer
    max_turn: float  # degrees: no single turn may be larger
    top_linear: float  # m/s: the fastest this robot may be told to go (--max-linear)
    top_angular: float  # rad/s (--max-angular)
    time_margin: float  # a motion may take this many times its time at cruising speed ...
    time_slack: float  # ... plus this many seconds; then it is stopped and reported

    #: Numeric settings that may be zero or negative (every other one must be positive).
    _signed: ClassVar[frozenset[str]] = frozenset({"imu_yaw_sign", "time_slack"})

    def check_limits(self) -> None:
        """Every number (a field typed float or int) finite, positive unless it may be
        signed, and within the robot's limits."""
        for item in fields(self):  # type: ignore[arg-type]
            value = getattr(self, item.name)
            if item.type not in ("float", "int", float, int) or isinstance(value, bool):
                continue
            if not math.isfinite(value):
                raise InvalidValue(item.name, f"{item.name} must be a finite number, not "
                                   f"{value}")
            if item.name not in self._signed and value <= 0:
                raise InvalidValue(item.name, f"{item.name} must be positive, not {value:g}")
        if self.time_slack < 0:
            raise InvalidValue("time_slack", "time_slack must not be negative")
        if self.time_margin < 1:
            raise InvalidValue("time_margin", f"time_margin must be at least 1 (a motion "
                               f"needs its own time), not {self.time_margin:g}")
        for name, limit, unit in (("step_length", "max_step_length", "m"),
                                  ("linear_speed", "top_linear", "m/s"),
                                  ("max_linear", "top_linear", "m/s"),
                                  ("angular_speed", "top_angular", "rad/s"),
                                  ("max_angular", "top_angular", "rad/s")):
            value, most = getattr(self, name), getattr(self, limit)
            if value > most:
                raise InvalidValue(name, f"{name} {value:g} {unit} is over the robot's limit "
                                   f"of {most:g} {unit} ({limit})")
        for name in ("watchdog_timeout", "guard_timeout"):  # the guard process's, if any
            value = getattr(self, name, None)
            if value is not None and value > MAX_WATCHDOG_TIMEOUT:
                raise InvalidValue(name, f"{name} {value:g} s is over the limit of "
                                   f"{MAX_WATCHDOG_TIMEOUT:g} s: the motors would run that "
                                   "long unattended")

    def tuning(self) -> MotionTuning:
        return MotionTuning(linear_speed=min(self.linear_speed, self.max_linear),
                            angular_speed=min(self.angular_speed, self.max_angular),
                            turn_tolerance=self.turn_tolerance,
                            move_tolerance=self.move_tolerance,
                            max_turn=self.max_turn, max_step=self.max_step_length,
                            time_margin=self.time_margin, time_slack=self.time_slack)

    @classmethod
    def from_settings(cls, settings: dict[str, Any]) -> Self:
        """The settings given (None: not given); a key this robot does not know is an error."""
        # the subclasses are dataclasses; this mixin is not, so mypy cannot see fields() apply
        known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(k for k, v in settings.items() if k not in known and v is not None)
        if unknown:
            raise ConfigError(f"the {cls.__name__} has no setting {', '.join(map(repr, unknown))}"
                              f"; its settings: {', '.join(sorted(known))}")
        return cls(**{k: v for k, v in settings.items() if v is not None})


@dataclass(frozen=True, slots=True)
class LoopResult:
    achieved: float  # degrees turned (clockwise) or metres moved along the start heading
    blocked: bool
    duration: float
    pose: Pose


def _speed(remaining: float, decel: float, low: float, high: float) -> float:
    """Cruise, then brake at constant deceleration: the fastest profile that still stops on
    the target (a proportional ramp spends most of its time crawling in the tail)."""
    return math.copysign(max(low, min(high, math.sqrt(2.0 * decel * abs(remaining)))),
                         remaining)


class _Progress:
    """Detects a stall: no progress of ``minimum`` within ``window`` seconds."""

    def __init__(self, window: float, minimum: float) -> None:
        self.window, self.minimum = window, minimum
        self._best = 0.0
        self._since = time.monotonic()

    def stalled(self, achieved: float) -> bool:
        now = time.monotonic()
        if abs(achieved) > self._best + self.minimum:
            self._best, self._since = abs(achieved), now
        return now - self._since > self.window


def time_budget(amount: float, speed: float, tuning: MotionTuning) -> float:
    """Seconds a closed loop may run: its time at cruising ``speed`` times the margin, plus
    the slack for accelerating, braking and settling."""
    return tuning.time_slack + tuning.time_margin * abs(amount) / speed


def check_bound(value: float, limit: float, what: str, unit: str, setting: str) -> None:
    """Refuse a motion beyond the robot's limit before anything moves (UsageError)."""
    if not math.isfinite(value) or abs(value) > limit:
        raise UsageError(f"{what} of {value:g} {unit} is beyond the robot's limit of "
                         f"{limit:g} {unit} ({setting}); nothing moved")


def turn_by(chassis: Chassis, degrees: float, tuning: MotionTuning,
            timeout: float | None = None) -> LoopResult:
    """Turn in place by ``degrees`` (clockwise positive) on odometry heading, within the
    time budget (MotionOverrunError when it runs over, once the robot is stopped)."""
    check_bound(degrees, tuning.max_turn, "a turn", "deg", "max_turn")
    start = time.monotonic()
    limit = timeout or time_budget(math.radians(degrees), tuning.angular_speed, tuning)
    origin = chassis.pose()
    turned, last, rate = 0.0, origin.heading, 0.0
    progress = _Progress(tuning.stall_time, 2.0)
    blocked = overran = False
    try:
        while True:
            pose = chassis.pose()
            turned += heading_difference(pose.heading, last)  # unwrapped: 180 deg turns work
            last = pose.heading
            # aim at where the robot will be once the last command has played out
            remaining = degrees - turned - math.degrees(rate) * tuning.lead
            if abs(remaining) <= tuning.turn_tolerance:
                break
            # hunting round the target on a loaded machine is settling, not a failure
            if progress.stalled(turned):
                blocked = abs(remaining) > SETTLE_BAND_DEGREES
                break
            if time.monotonic() - start > limit:
                overran = abs(remaining) > SETTLE_BAND_DEGREES
                break
            rate = _speed(math.radians(remaining), tuning.angular_decel, tuning.min_angular,
                          tuning.angular_speed)
            chassis.command(0.0, -rate)  # clockwise heading = negative ROS yaw rate
            wait(tuning.period)  # a signal's stop ends it
    finally:
        _halt(chassis)
    if overran:
        raise MotionOverrunError(
            f"a turn of {degrees:+.1f} deg overran its time budget of {limit:.1f} s (turned "
            f"{turned:+.1f} deg); the robot was stopped. A slow or slipping chassis, or "
            "odometry that lags: check the battery and the floor, or raise time_margin")
    pose = _settle(chassis, tuning)
    turned += heading_difference(pose.heading, last)
    return LoopResult(turned, blocked, time.monotonic() - start, pose)


def move_by(chassis: Chassis, distance: float, tuning: MotionTuning,
            timeout: float | None = None, heading: float | None = None) -> LoopResult:
    """Drive ``distance`` metres (negative: backwards) along ``heading`` (default: the
    current one), steering back to it against drift, within the time budget
    (MotionOverrunError when it runs over, once the robot is stopped)."""
    # an undo may ask back a hair more than a full step: odometry overshoots by millimetres
    check_bound(distance, tuning.max_step + SETTLE_BAND_METRES, "a move", "m",
                "max_step_length")
    start = time.monotonic()
    limit = timeout or time_budget(distance, tuning.linear_speed, tuning)
    origin = chassis.pose()
    hold = origin.heading if heading is None else heading
    fx, fy = heading_vector(hold)
    progress = _Progress(tuning.stall_time, 0.01)
    blocked = overran = False
    speed = along = 0.0
    try:
        while True:
            pose = chassis.pose()
            along = (pose.x - origin.x) * fx + (pose.y - origin.y) * fy
            remaining = distance - along - speed * tuning.lead
            if abs(remaining) <= tuning.move_tolerance:
                break
            if progress.stalled(along):
                blocked = abs(remaining) > SETTLE_BAND_METRES
                break
            if time.monotonic() - start > limit:
                overran = abs(remaining) > SETTLE_BAND_METRES
                break
            speed = _speed(remaining, tuning.linear_decel, tuning.min_linear,
                           tuning.linear_speed)
            # hold the start heading: steer back against drift (clockwise error -> CCW rate)
            error = heading_difference(hold, pose.heading)
            chassis.command(speed, -tuning.heading_gain * math.radians(error))
            wait(tuning.period)  # a signal's stop ends it
    finally:
        _halt(chassis)
    if overran:
        raise MotionOverrunError(
            f"a move of {distance:+.2f} m overran its time budget of {limit:.1f} s (moved "
            f"{along:+.2f} m); the robot was stopped. A slow or slipping chassis, or "
            "odometry that lags: check the battery and the floor, or raise time_margin")
    pose = _settle(chassis, tuning)
    along = (pose.x - origin.x) * fx + (pose.y - origin.y) * fy
    return LoopResult(along, blocked, time.monotonic() - start, pose)


def _halt(chassis: Chassis) -> None:
    """Zero velocity at the end of a loop. A robot's ``stop()`` never raises and knows
    whether its link is down; a bare chassis gets a zero command."""
    stop = getattr(chassis, "stop", None)
    try:
        if callable(stop):
            stop()
        else:
            chassis.command(0.0, 0.0)
    except Exception as error:  # a dead link must not mask the error that ended the loop
        log.error("could not command zero velocity: %s", error)


def _settle(chassis: Chassis, tuning: MotionTuning) -> Pose:
    wait(tuning.settle_time)
    return chassis.pose()


#: A stale reading found after the loop itself paused this long (this process descheduled
#: on a loaded computer, a long garbage collection) is read again once after as long: the
#: loop may look before the reader thread has taken in what arrived meanwhile.
SILENCE_GRACE = 0.05


class SilenceCheck:
    """Raises RobotConnectionError when a stream (odometry, chassis feedback) last arrived
    more than a timeout ago. A loop that looks every few milliseconds learns of a silence at
    once; one that had paused itself first gives the reader :data:`SILENCE_GRACE`, so that
    its own lateness is not taken for the robot's silence."""

    def __init__(self) -> None:
        self._looked: float | None = None

    def __call__(self, latest: Callable[[], float | None], timeout: float, what: str) -> None:
        now = time.monotonic()
        paused = self._looked is None or now - self._looked > SILENCE_GRACE
        self._looked = now
        last = latest()
        if _age(last) > timeout and paused:
            wait(SILENCE_GRACE)  # sleeps: the reader threads run meanwhile
            last = latest()
            self._looked = time.monotonic()
        if last is None:
            raise RobotConnectionError(f"no {what} received yet")
        age = _age(last)
        if age > timeout:
            raise RobotConnectionError(f"{what} went silent: nothing for {age:.1f} s "
                                       f"(limit {timeout:.1f} s)")


def _age(last: float | None) -> float:
    return math.inf if last is None else time.monotonic() - last


# ------------------------------------------------------------------ macro actions, views
#: Headings within this many degrees of a multiple of 90 count as on the grid.
GRID_SNAP = 20.0


def grid_heading(heading: float) -> float:
    """The nearest multiple of 90 degrees when ``heading`` is close to one, else itself.

    The agent's maps count in quarter turns of the odometry frame; aiming every turn and move
    at the grid keeps small turn errors from adding up over an episode."""
    nearest = round(heading / 90.0) * 90.0
    return normalize_heading(nearest) if abs(heading - nearest) <= GRID_SNAP else heading


def turn_to(chassis: Chassis, heading: float, tuning: MotionTuning) -> LoopResult:
    """Turn to an absolute odometry heading; aiming at absolute headings keeps the errors of
    successive turns from adding up."""
    return turn_by(chassis, heading_difference(heading, chassis.pose().heading), tuning)


def capture_turning(chassis: Chassis, grab: Callable[[Direction, float], View],
                    tuning: MotionTuning) -> tuple[tuple[View, ...], Pose]:
    """The paper's capture: a view, then a clockwise quarter turn, four times, back to front.

    ``grab(direction, heading)`` takes one picture once the robot is still. Returns the views
    and the pose at the end (facing the front again).
    """
    origin = chassis.pose()
    origin = Pose(origin.x, origin.y, grid_heading(origin.heading))
    views = []
    for direction in Direction:
        if direction is not Direction.FRONT:
            result = turn_to(chassis, origin.heading + direction.offset, tuning)
            if result.blocked:
                log.warning("the turn to the %s view was blocked; the view may be off",
                            direction.label)
        views.append(grab(direction, normalize_heading(origin.heading + direction.offset)))
    back = turn_to(chassis, origin.heading, tuning)
    if back.blocked:
        log.warning("the turn back to the front was blocked")
    return tuple(views), back.pose


def execute_macro(chassis: Chassis, action: MacroAction, distance: float | None,
                  step_length: float, tuning: MotionTuning,
                  truth: Callable[[], Pose | None] | None = None,
                  front: float | None = None) -> MotionResult:
    """One macro action, closed loop: the turn, then the move; a stall counts as blocked.

    ``front``: the heading the action's turn is relative to when the robot faces elsewhere
    (after a pipelined capture it faces the last view): the turn back is part of this one."""
    begin = time.monotonic()
    true_before = truth() if truth else None
    turned, moved, blocked = 0.0, 0.0, False
    current = chassis.pose().heading
    target = normalize_heading((grid_heading(current) if front is None else front)
                               + action.turn)
    delta = heading_difference(target, current)
    if action.turn or (front is not None and action is not MacroAction.STOP
                       and abs(delta) > tuning.turn_tolerance):
        if action.turn > 0 and delta < -90.0 and front is None:  # a turn-around: clockwise
            delta += 360.0
        result = turn_by(chassis, delta, tuning)
        turned, blocked = result.achieved, result.blocked
    if not blocked and action.translation:
        length = step_length if distance is None else distance
        result = move_by(chassis, action.translation * length, tuning, heading=target)
        moved, blocked = result.achieved, result.blocked
    if action is MacroAction.STOP:
        chassis.command(0.0, 0.0)
    pose = chassis.pose()
    true_after = truth() if truth else None
    travelled = abs(moved)
    if true_before is not None and true_after is not None:
        travelled = true_before.distance_to(true_after)
    return MotionResult(action=action, pose=pose, collided=blocked,
                        obstacle="unknown" if blocked else None, distance_moved=travelled,
                        angle_turned=turned, duration=time.monotonic() - begin,
                        true_pose=true_after)
