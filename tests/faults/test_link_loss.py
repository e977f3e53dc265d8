"""A link that drops gives one clear message: what happened, whether zero velocity went out,
what to check; never a traceback. A --port that cannot be opened is a usage error (exit 2)."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from brainnav.cli.main import main
from brainnav.errors import LinkLostError
from brainnav.robots.limo_protocol import FakeChassis
from brainnav.types import MacroAction

from .conftest import (
    BRAINNAV,
    LIMO_QUICK,
    assert_stopped_at_once,
    limo_run,
    settled_commands,
    spawn,
    summary_of,
    wait_until_moving,
)


def _drop(chassis: FakeChassis) -> None:
    chassis.silent = True  # the controller hangs: the port stays open, feedback stops


def _pull(chassis: FakeChassis) -> None:
    chassis.disconnect()  # the cable comes off: reads and writes fail


@pytest.mark.parametrize(("fault", "zero"),
                         [(_drop, "zero velocity was sent"),
                          (_pull, "zero velocity could NOT be sent")],
                         ids=["feedback-silent", "cable-pulled"])
def test_a_lost_link_is_one_clear_message(chassis: FakeChassis, tmp_path: Path,
                                          fault: Callable[[FakeChassis], None],
                                          zero: str) -> None:
    out = tmp_path / "run"
    process = spawn(limo_run(chassis.port, out))
    wait_until_moving(chassis, process)
    time.sleep(0.2)
    dropped = time.monotonic()
    fault(chassis)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 1, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr  # one message, no traceback, no repeats
    message = lines[0]
    assert message.startswith("brainnav: error: ") and zero in message
    assert "Check the serial cable" in message
    assert "could not command zero velocity" not in stderr
    if fault is _drop:  # the chassis still listens: it got the zero, and nothing after
        assert "went silent" in message
        assert_stopped_at_once(settled_commands(chassis, dropped), 2.0)
    else:
        assert "serial link" in message and "remote control" in message
    assert summary_of(out)["reason"].startswith("error: ")


def test_a_port_that_does_not_exist_exits_2(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    code = main(["run", "--robot", "limo", "--port", "/dev/brainnav-no-such-port",
                 *LIMO_QUICK, "--perception", "blind", "--no-experience", "--out", str(out),
                 "Find a chair"])
    error = capsys.readouterr().err
    assert code == 2, error
    assert error.startswith("brainnav: error: --port /dev/brainnav-no-such-port: cannot open")
    assert not (out / "episode.jsonl").exists()


def test_a_port_that_cannot_be_opened_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    # /dev/null exists but is no serial port: pyserial cannot configure it
    code = main(["robot", "check", "--robot", "limo", "--port", os.devnull, *LIMO_QUICK])
    error = capsys.readouterr().err
    assert code == 2 and "--port /dev/null: cannot open the Limo serial port" in error, error


@pytest.mark.slow  # a subprocess
def test_a_ros2_robot_whose_driver_dies_says_the_zero_went_out(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """`sim serve` stands in for the robot's driver; SIGTERM ends it (exit 143) and the
    robot's next motion ends in one LinkLostError, the zero velocity published."""
    pytest.importorskip("rclpy")
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot
    from ros2_fakes import free_domain

    domain = free_domain(161, 230)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    server = spawn([*BRAINNAV, "sim", "serve", "--ros2", "--width", "64", "--height", "48"])
    try:
        assert server.stdout is not None and "serving scene" in server.stdout.readline()
        robot = Ros2Robot(Ros2Config(domain_id=domain, topic_timeout=0.5))
        with robot:
            server.send_signal(signal.SIGTERM)
            assert server.wait(timeout=30) == 143
            with pytest.raises(LinkLostError) as lost:
                robot.execute(MacroAction.FORWARD)
            message = str(lost.value)
            assert "odometry on 'odom' went silent" in message
            assert "zero velocity was sent on /cmd_vel" in message and "ROS_DOMAIN_ID" in message
            assert robot.guard.last_command == (0.0, 0.0)
    finally:
        if server.poll() is None:
            server.kill()
        server.communicate(timeout=30)


def test_a_link_lost_while_idle_is_said_once_at_close(chassis: FakeChassis,
                                                      caplog: pytest.LogCaptureFixture) -> None:
    from brainnav.robots.limo import LimoConfig, LimoRobot

    robot = LimoRobot(LimoConfig(port=chassis.port, camera="synthetic"))
    with caplog.at_level("ERROR"), robot:
        chassis.disconnect()  # while the agent waits on a model, say
        time.sleep(0.2)
        robot.stop()  # the agent's stop finds out: quiet, it cannot raise
        robot.stop()
    said = [r.getMessage() for r in caplog.records]
    assert len(said) == 1 and "zero velocity could NOT be sent" in said[0], said
    assert robot.monitor.error is not None and robot.monitor.error.zero_sent is False


def test_a_raised_loss_is_not_said_again_at_close(chassis: FakeChassis,
                                                  caplog: pytest.LogCaptureFixture) -> None:
    from brainnav.robots.limo import LimoConfig, LimoRobot

    robot = LimoRobot(LimoConfig(port=chassis.port, camera="synthetic", feedback_timeout=0.2))
    lost = pytest.raises(LinkLostError, match="zero velocity was sent")
    with caplog.at_level("ERROR"), lost, robot:
        chassis.silent = True
        time.sleep(0.4)
        robot.execute(MacroAction.TURN_RIGHT)
    assert caplog.records == []


#: The issue's bound: zero velocity within this long of the chassis' last feedback.
FEEDBACK_LOSS_STOP = 0.2


def test_feedback_loss_mid_turn_stops_the_robot_within_0_2_s(chassis: FakeChassis) -> None:
    from brainnav.robots.limo import LimoConfig, LimoRobot

    silenced: list[float] = []

    def silence_mid_turn() -> None:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            last = chassis.last_command
            if last is not None and last.angular:
                time.sleep(0.3)
                silenced.append(time.monotonic())
                chassis.silent = True  # the controller hangs: the port stays open
                return
            time.sleep(0.005)

    robot = LimoRobot(LimoConfig(port=chassis.port, camera="synthetic"))
    with robot:
        threading.Thread(target=silence_mid_turn, daemon=True).start()
        with pytest.raises(LinkLostError, match=r"went silent.*zero velocity was sent"):
            robot.execute(MacroAction.TURN_AROUND)
    assert silenced, "the turn never started"
    zero = assert_stopped_at_once(settled_commands(chassis, silenced[0]), FEEDBACK_LOSS_STOP)
    print(f"zero velocity {zero * 1000:.0f} ms after the last feedback")
