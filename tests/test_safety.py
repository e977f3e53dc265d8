"""Speed clamps, the watchdog, stopping at exit, and the closed loops on a kinematic chassis."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import threading
import time

import pytest

from brainnav.errors import RobotConnectionError, RobotError, UsageError
from brainnav.robots.safety import (
    SILENCE_GRACE,
    MotionTuning,
    MotorGuard,
    SilenceCheck,
    SpeedLimits,
    Watchdog,
    execute_macro,
    move_by,
    turn_by,
)
from brainnav.types import MacroAction, Pose

TUNING = MotionTuning(linear_speed=0.5, angular_speed=2.0, period=0.01, settle_time=0.02,
                      stall_time=0.3)


class KinematicChassis:
    """Integrates commands on a thread, like motors; a wall stops forward motion at ``wall``."""

    def __init__(self, wall: float = math.inf, latency: float = 0.02) -> None:
        self.x = self.y = self.heading = 0.0
        self.wall = wall
        self.latency = latency
        self.sent: list[tuple[float, float]] = []
        self._velocity = (0.0, 0.0)
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        last = time.monotonic()
        while not self._done.wait(0.005):
            now = time.monotonic()
            dt, last = now - last, now
            linear, angular = self._velocity
            self.heading -= math.degrees(angular) * dt
            rad = math.radians(self.heading)
            y = self.y + linear * dt * math.cos(rad)
            if y < self.wall:
                self.x += linear * dt * math.sin(rad)
                self.y = y

    def command(self, linear: float, angular: float) -> None:
        self.sent.append((linear, angular))
        velocity = (linear, angular)
        threading.Timer(self.latency, lambda: setattr(self, "_velocity", velocity)).start()

    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.heading)

    def close(self) -> None:
        self._done.set()


@pytest.fixture
def chassis():  # type: ignore[no-untyped-def]
    body = KinematicChassis()
    yield body
    body.close()


def test_limits_clamp_and_reject_nan() -> None:
    limits = SpeedLimits(max_linear=0.5, max_angular=1.0)
    assert limits.clamp(2.0, -3.0) == (0.5, -1.0)
    assert limits.clamp(0.2, 0.3) == (0.2, 0.3)
    assert limits.clamp(math.nan, 0.3) == (0.0, 0.0)
    with pytest.raises(UsageError):
        SpeedLimits(max_linear=0.0)


def test_watchdog_fires_once_per_silence_and_only_while_moving() -> None:
    fired: list[float] = []
    dog = Watchdog(0.1, lambda: fired.append(time.monotonic()))
    try:
        time.sleep(0.25)
        assert fired == []  # never armed: a robot at rest needs no keep-alive
        dog.feed(armed=True)
        time.sleep(0.3)
        assert len(fired) == 1
        dog.feed(armed=True)
        for _ in range(5):  # commands keep coming: no stop
            time.sleep(0.04)
            dog.feed(armed=True)
        assert len(fired) == 1
    finally:
        dog.close()


def test_guard_clamps_feeds_the_watchdog_and_closes() -> None:
    sent: list[tuple[float, float]] = []
    guard = MotorGuard(lambda v, w: sent.append((v, w)), SpeedLimits(0.4, 1.0), 0.1)
    assert guard.command(1.0, -2.0) == (0.4, -1.0)
    time.sleep(0.3)
    assert sent[-1] == (0.0, 0.0) and guard.watchdog.fired == 1
    guard.close()
    guard.close()  # idempotent
    guard.stop()  # harmless after close
    with pytest.raises(RobotError, match="closed"):
        guard.command(0.1, 0.0)


@pytest.mark.slow  # a subprocess
def test_guard_stops_at_interpreter_exit() -> None:
    script = textwrap.dedent("""
        from brainnav.robots.safety import MotorGuard, SpeedLimits
        guard = MotorGuard(lambda v, w: print(f"sent {v} {w}", flush=True), SpeedLimits())
        guard.command(0.3, 0.2)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["sent 0.3 0.2", "sent 0.0 0.0"]


@pytest.mark.parametrize("degrees", [90.0, -90.0, 180.0, 30.0])
def test_closed_loop_turn(chassis: KinematicChassis, degrees: float) -> None:
    result = turn_by(chassis, degrees, TUNING)
    assert abs(chassis.heading - degrees) < 3.0
    assert result.achieved == pytest.approx(chassis.heading, abs=0.5)
    assert not result.blocked
    assert chassis.sent[-1] == (0.0, 0.0)


def test_closed_loop_move_holds_the_heading(chassis: KinematicChassis) -> None:
    result = move_by(chassis, 0.3, TUNING)
    assert chassis.y == pytest.approx(0.3, abs=0.02)
    assert abs(chassis.x) < 0.01 and not result.blocked
    back = move_by(chassis, -0.3, TUNING)
    assert chassis.y == pytest.approx(0.0, abs=0.02) and back.achieved < 0


def test_a_stalled_move_is_reported_blocked() -> None:
    body = KinematicChassis(wall=0.2)
    try:
        result = execute_macro(body, MacroAction.FORWARD, None, 0.5, TUNING)
        assert result.collided and result.obstacle == "unknown"
        assert result.distance_moved == pytest.approx(0.2, abs=0.02)
        assert body.sent[-1] == (0.0, 0.0)
    finally:
        body.close()


def test_a_lost_link_in_the_loop_still_tries_to_stop(chassis: KinematicChassis) -> None:
    calls = {"n": 0}
    real_pose = chassis.pose

    def dying_pose() -> Pose:
        calls["n"] += 1
        if calls["n"] > 5:
            raise RobotConnectionError("odometry went silent")
        return real_pose()

    chassis.pose = dying_pose  # type: ignore[method-assign]
    with pytest.raises(RobotConnectionError):
        turn_by(chassis, 90.0, TUNING)
    assert chassis.sent[-1] == (0.0, 0.0)


def test_a_silence_check_names_what_never_came_and_what_went_silent() -> None:
    check = SilenceCheck()
    check(time.monotonic, 1.0, "odometry")
    with pytest.raises(RobotConnectionError, match="no odometry received"):
        check(lambda: None, 1.0, "odometry")
    with pytest.raises(RobotConnectionError, match="odometry went silent"):
        check(lambda: time.monotonic() - 5.0, 1.0, "odometry")


def test_a_loop_that_paused_gives_the_reader_a_moment_to_catch_up() -> None:
    """Right after this process was descheduled the latest arrival is old, though the robot
    kept talking: the reader thread takes it in within the grace, and that is no silence."""
    check = SilenceCheck()
    arrivals = [time.monotonic() - 0.3]
    threading.Timer(0.01, lambda: arrivals.append(time.monotonic())).start()
    check(lambda: arrivals[-1], 0.1, "odometry")
    assert len(arrivals) == 2


def test_a_loop_that_kept_looking_learns_of_a_silence_at_once() -> None:
    check = SilenceCheck()
    last = time.monotonic()
    check(lambda: last, 0.1, "odometry")
    while time.monotonic() - last < 0.08:  # looking every millisecond, as a control loop does
        check(lambda: last, 0.1, "odometry")
        time.sleep(0.001)
    time.sleep(0.025)  # the silence passes its limit between two looks, well within the grace
    begin = time.monotonic()
    with pytest.raises(RobotConnectionError, match="odometry went silent"):
        check(lambda: last, 0.1, "odometry")
    assert time.monotonic() - begin < SILENCE_GRACE / 2
