"""The Limo robot against a fake chassis on a pseudo-terminal that speaks the protocol."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from brainnav.errors import RobotConnectionError, RobotError
from brainnav.interfaces import Capability, observed_capabilities
from brainnav.robots.limo import LimoConfig, LimoRobot
from brainnav.robots.limo_protocol import FakeChassis
from brainnav.types import Direction, MacroAction

pytest.importorskip("serial")

FAST = {"camera": "synthetic", "width": 64, "height": 48, "angular_speed": 2.5,
        "max_angular": 2.5, "linear_speed": 1.0, "max_linear": 1.0}


@pytest.fixture
def chassis() -> Iterator[FakeChassis]:
    with FakeChassis() as fake:
        yield fake


@pytest.fixture
def robot(chassis: FakeChassis) -> Iterator[LimoRobot]:
    with LimoRobot(LimoConfig(port=chassis.port, **FAST)) as limo:
        yield limo


def _zeroed(chassis: FakeChassis, timeout: float = 3.0) -> bool:
    """Whether the chassis' last command is zero velocity, once its reader has caught up
    (on a loaded machine the pty may still hold the final frame for a moment)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        last = chassis.last_command
        if last is not None and (last.linear, last.angular) == (0.0, 0.0):
            return True
        time.sleep(0.02)
    return False


def _when_turning(chassis: FakeChassis, then: Callable[[], None]) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        last = chassis.last_command
        if last is not None and last.angular:
            time.sleep(0.2)
            then()
            return
        time.sleep(0.005)


def _true_turn(chassis: FakeChassis, before: float) -> float:
    return -(chassis.yaw - before)  # the chassis yaw is counter-clockwise


def test_connects_in_command_mode_and_reads_the_battery(chassis: FakeChassis,
                                                        robot: LimoRobot) -> None:
    # the chassis thread reads the pty on its own schedule: give a loaded machine time
    deadline = time.monotonic() + 3.0
    while (robot.battery_voltage is None or not chassis.command_mode) \
            and time.monotonic() < deadline:
        time.sleep(0.02)
    assert chassis.command_mode
    assert robot.battery_voltage == pytest.approx(12.1)
    assert chassis.bad_frames == 0


@pytest.mark.parametrize(("action", "degrees"), [(MacroAction.TURN_RIGHT, 90.0),
                                                 (MacroAction.TURN_LEFT, -90.0),
                                                 (MacroAction.TURN_AROUND, 180.0)])
def test_closed_loop_turn_is_within_3_degrees(chassis: FakeChassis, robot: LimoRobot,
                                              action: MacroAction, degrees: float) -> None:
    before = chassis.yaw
    result = robot.execute(action)
    assert abs(_true_turn(chassis, before) - degrees) < 3.0
    assert abs(result.angle_turned - degrees) < 3.0
    assert not result.collided
    assert chassis.last_command is not None and chassis.last_command.angular == 0.0


def test_turn_on_wheel_odometry_only(chassis: FakeChassis) -> None:
    with LimoRobot(LimoConfig(port=chassis.port, yaw_source="wheels", **FAST)) as robot:
        before = chassis.yaw
        robot.execute(MacroAction.TURN_RIGHT)
        assert abs(_true_turn(chassis, before) - 90.0) < 3.0


def test_forward_move_is_closed_loop_on_odometry(chassis: FakeChassis,
                                                 robot: LimoRobot) -> None:
    result = robot.execute(MacroAction.FORWARD, distance=0.4)
    travelled = math.hypot(chassis.x, chassis.y)
    assert travelled == pytest.approx(0.4, abs=0.02)
    assert result.pose.y == pytest.approx(0.4, abs=0.02)  # forward is +y in BrainNav poses
    assert abs(result.pose.x) < 0.02


def test_capture_turns_through_four_views_and_returns(chassis: FakeChassis,
                                                      robot: LimoRobot) -> None:
    observation = robot.capture()
    assert [v.direction for v in observation.views] == list(Direction)
    assert [round(v.heading) for v in observation.views] == [0, 90, 180, 270]
    assert all(v.rgb.shape == (48, 64, 3) for v in observation.views)
    # one full clockwise turn (not none, not two); the fake chassis runs in real time, and on a
    # loaded machine the closed-loop turn settles a few degrees off, as a real one may
    assert abs(chassis.yaw + 360.0) < 6.0
    assert min(abs(observation.pose.heading), abs(observation.pose.heading - 360)) < 6.0


def test_observations_carry_images_and_no_truth(robot: LimoRobot) -> None:
    observation = robot.capture()
    assert observation.truth is None  # only a simulator knows what is in view
    assert observed_capabilities(observation) == robot.provides == frozenset({Capability.RGB})


def test_missing_camera_is_a_clear_error(chassis: FakeChassis) -> None:
    with pytest.raises(RobotError, match="cannot open camera"):
        LimoRobot(LimoConfig(port=chassis.port, camera="/dev/video-none")).connect()
    time.sleep(0.1)
    assert not chassis.command_mode  # the camera is opened before the motors are enabled


def test_silent_port_is_a_connection_error(chassis: FakeChassis) -> None:
    chassis.silent = True
    with pytest.raises(RobotConnectionError, match="no odometry from the Limo"):
        LimoRobot(LimoConfig(port=chassis.port, connect_timeout=0.3, **FAST)).connect()
    with pytest.raises(RobotConnectionError, match="cannot open the Limo serial port"):
        LimoRobot(LimoConfig(port="/dev/does-not-exist", **FAST)).connect()


def test_building_the_robot_enables_nothing(chassis: FakeChassis) -> None:
    # composition may still refuse the agent: until connect() the motors stay disabled
    robot = LimoRobot(LimoConfig(port=chassis.port, **FAST))
    time.sleep(0.2)
    assert not chassis.command_mode and chassis.commands == []
    with pytest.raises(RobotConnectionError, match="not connected"):
        robot.command(0.2, 0.0)
    robot.stop()  # always safe
    with robot:
        deadline = time.monotonic() + 3.0
        while not chassis.command_mode and time.monotonic() < deadline:
            time.sleep(0.02)
        assert chassis.command_mode
    with pytest.raises(RobotConnectionError, match="closed"):
        robot.connect()


def test_watchdog_zeroes_the_motors_when_commands_stop(chassis: FakeChassis) -> None:
    config = LimoConfig(port=chassis.port, watchdog_timeout=0.2, **FAST)
    with LimoRobot(config) as robot:
        robot.command(0.2, 0.0)  # then the caller hangs: no more commands
        time.sleep(0.6)
        assert robot.guard.watchdog.fired == 1
        assert chassis.last_command is not None and chassis.last_command.linear == 0.0
        moved = chassis.x
        time.sleep(0.2)
        assert chassis.x == pytest.approx(moved, abs=0.005)


def test_speeds_are_clamped(chassis: FakeChassis) -> None:
    with LimoRobot(LimoConfig(port=chassis.port, **{**FAST, "max_linear": 0.3,
                                                    "max_angular": 1.0})) as robot:
        robot.command(5.0, -9.0)
        time.sleep(0.05)
        assert chassis.last_command is not None
        assert (chassis.last_command.linear, chassis.last_command.angular) == (0.3, -1.0)
        robot.stop()


def test_motors_are_zeroed_at_exit(chassis: FakeChassis, tmp_path: Path) -> None:
    # the process drives, then ends without stopping or closing: the atexit hook must stop
    script = textwrap.dedent(f"""
        from brainnav.robots.limo import LimoConfig, LimoRobot
        robot = LimoRobot(LimoConfig(port={chassis.port!r}, camera="synthetic"))
        robot.connect()
        robot.command(0.3, 0.5)
        print("driving", flush=True)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 0, done.stderr
    assert _zeroed(chassis)
    driving = [c for _, c in chassis.commands if c.linear or c.angular]
    assert driving, "the subprocess never drove"


def test_motors_are_zeroed_on_an_exception(chassis: FakeChassis) -> None:
    with pytest.raises(ZeroDivisionError), LimoRobot(LimoConfig(port=chassis.port,
                                                                **FAST)) as robot:
        robot.command(0.3, 0.0)
        _ = 1 / 0
    assert _zeroed(chassis)


def test_a_disconnect_ends_the_episode_cleanly(chassis: FakeChassis, tmp_path: Path) -> None:
    from brainnav import RunOptions
    from brainnav.run.runner import run_episode

    # blind perception: the Limo's observations carry no simulator truth to read
    options = RunOptions(robot="limo", perception="blind", max_steps=25, out=tmp_path / "run",
                         experience=False, reports=False,
                         extras={"robot": {"port": chassis.port, **FAST,
                                           "feedback_timeout": 0.3}})
    # the cable comes off mid-episode: once the robot turns (a timer from the start raced a
    # slow start-up on a loaded machine, and came before the port was open)
    threading.Thread(target=_when_turning, args=(chassis, chassis.disconnect),
                     daemon=True).start()
    begin = time.monotonic()
    with pytest.raises(RobotConnectionError, match=r"serial link|went silent"):
        run_episode("Find a blue trash can", options)
    assert time.monotonic() - begin < 10.0
    records = [json.loads(line) for line in
               (tmp_path / "run" / "episode.jsonl").read_text().splitlines()]
    errors = [r for r in records if r["type"] == "event" and r["kind"] == "error"]
    # the log says why, and whether the zero velocity went out (a RobotConnectionError)
    assert errors and "LinkLostError" in errors[0]["message"]
    assert "zero velocity" in errors[0]["message"]
    summary = records[-1]
    assert summary["type"] == "summary" and summary["reason"].startswith("error:")
    assert not summary["stopped"]


def test_robot_check_on_the_fake_chassis(chassis: FakeChassis,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    from brainnav.cli.main import main

    code = main(["robot", "check", "--robot", "limo", "--port", chassis.port,
                 "--camera", "synthetic", "--move", "--angle", "45"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "battery:   12.1 V" in out
    assert "odometry:" in out and "camera:" in out
    assert "turned +4" in out  # 45 deg asked, within a few degrees
