"""The Limo's own state (the 0x211 system frame), read and obeyed: an E-stopped chassis, one
held by the remote control, one in Ackermann mode or with a fault bit is refused by name before
anything moves, and a change during a run stops the episode with that reason, never as an
obstacle."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from brainnav.cli.main import main
from brainnav.errors import ChassisStateError
from brainnav.robots.limo import LimoConfig, LimoRobot
from brainnav.robots.limo_protocol import FakeChassis, SystemState
from brainnav.types import MacroAction

pytest.importorskip("serial")

FAST = {"camera": "synthetic", "width": 64, "height": 48, "angular_speed": 2.5,
        "max_angular": 2.5, "linear_speed": 1.0, "max_linear": 1.0, "connect_timeout": 0.6}
QUICK = ["--camera", "synthetic", "--angular-speed", "2.5", "--max-angular", "2.5"]


def _estop(chassis: FakeChassis) -> None:
    chassis.vehicle_state = 0x01


def _remote(chassis: FakeChassis) -> None:
    chassis.remote_control = True


def _ackermann(chassis: FakeChassis) -> None:
    chassis.motion_mode = 0x01


def _motor_fault(chassis: FakeChassis) -> None:
    chassis.error_code = 0x0010  # motor 2 communication


#: (what is set on the chassis, what the refusal must say, what it tells the user to do)
STATES: list[tuple[Callable[[FakeChassis], None], str, str]] = [
    (_estop, "E-stopped (vehicle state 0x01)", "release the emergency stop"),
    (_remote, "held by the remote control (control mode 0x00)", "switch the remote control"),
    (_ackermann, "Ackermann mode (motion mode 0x01)", "four-wheel differential mode"),
    (_motor_fault, "motor 2 communication (error code 0x0010)", "power the chassis off"),
]
IDS = ["e-stop", "remote-control", "ackermann", "motor-fault"]


@pytest.fixture
def chassis() -> Iterator[FakeChassis]:
    with FakeChassis() as fake:
        yield fake


def _motions(chassis: FakeChassis) -> list[tuple[float, float]]:
    return [(c.linear, c.angular) for _, c in chassis.commands if c.linear or c.angular]


# ------------------------------------------------------------------------- the frame
def test_each_state_says_what_is_wrong_and_what_to_do() -> None:
    normal = SystemState(0, 1, 12.0, 0, 0)
    assert normal.problem() is None
    assert "four-wheel differential" in normal.describe()
    warned = SystemState(0, 2, 11.0, 0x0002 | 0x0004 | 0x0200, 0)
    assert warned.problem() is None  # warnings are reported, they stop nothing
    assert warned.warnings == ["battery low", "remote control signal lost",
                               "high-level communication"]
    faulty = SystemState(0, 1, 12.0, 0x0001 | 0x0100, 0)
    assert faulty.faults == ["battery fault", "motor driver"]
    assert "battery fault, motor driver" in (faulty.problem() or "")
    assert "exception (vehicle state 0x02" in (SystemState(2, 1, 12.0, 0, 0).problem() or "")
    assert "motion mode 0x03" in (SystemState(0, 1, 12.0, 0, 3).problem() or "")
    # the E-stop comes first whatever else is wrong: it is what the user must see first
    assert "E-stopped" in (SystemState(1, 0, 12.0, 0x0100, 1).problem() or "")


# --------------------------------------------------------------- refused before moving
@pytest.mark.parametrize(("state", "named", "advice"), STATES, ids=IDS)
def test_a_chassis_in_a_bad_state_is_refused_at_connect(chassis: FakeChassis,
                                                        state: Callable[[FakeChassis], None],
                                                        named: str, advice: str) -> None:
    state(chassis)
    robot = LimoRobot(LimoConfig(port=chassis.port, **FAST))
    with pytest.raises(ChassisStateError) as refused:
        robot.connect()
    message = str(refused.value)
    assert named in message and advice in message and "nothing was moved" in message
    assert _motions(chassis) == []


@pytest.mark.parametrize(("state", "named", "advice"), STATES, ids=IDS)
def test_robot_check_and_run_refuse_it_by_name(chassis: FakeChassis, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str],
                                               state: Callable[[FakeChassis], None],
                                               named: str, advice: str) -> None:
    state(chassis)
    code = main(["robot", "check", "--robot", "limo", "--port", chassis.port, *QUICK,
                 "--move"])
    error = capsys.readouterr().err
    assert code == 1 and error.startswith("brainnav: error: ") and named in error, error
    out = tmp_path / "run"
    # a refused chassis is refused once the connect timeout is out: the run config's (robot
    # check has no setting for it, and waits its 2 s)
    config = tmp_path / "run.toml"
    config.write_text(f"[robot]\nconnect_timeout = {FAST['connect_timeout']}\n",
                      encoding="utf-8")
    code = main(["run", "--robot", "limo", "--port", chassis.port, *QUICK, "--width", "64",
                 "--height", "48", "--perception", "blind", "--no-experience", "--out",
                 str(out), "--config", str(config), "Find a blue trash can"])
    error = capsys.readouterr().err
    assert code == 1 and named in error and advice in error, error
    assert not (out / "episode.jsonl").exists()  # refused before the episode began
    assert _motions(chassis) == []


def test_warning_bits_are_reported_and_stop_nothing(chassis: FakeChassis,
                                                    capsys: pytest.CaptureFixture[str],
                                                    caplog: pytest.LogCaptureFixture) -> None:
    chassis.error_code = 0x0004  # the remote control is switched off: normal for BrainNav
    with caplog.at_level("WARNING"):
        code = main(["robot", "check", "--robot", "limo", "--port", chassis.port, *QUICK])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "chassis errors: remote control signal lost" in captured.out
    assert "state:     vehicle normal (0x00), control commanded (CAN) (0x01)" in captured.out
    said = [r.getMessage() for r in caplog.records]
    assert said == ["the Limo chassis reports: remote control signal lost"], said  # once


# ------------------------------------------------------------------ a change mid-run
@pytest.mark.parametrize(("state", "named", "advice"), STATES, ids=IDS)
def test_a_state_change_mid_turn_stops_with_its_reason(chassis: FakeChassis,
                                                       state: Callable[[FakeChassis], None],
                                                       named: str, advice: str) -> None:
    robot = LimoRobot(LimoConfig(port=chassis.port, **FAST))
    with robot:
        _when_turning(chassis, lambda: state(chassis))
        began = time.monotonic()
        with pytest.raises(ChassisStateError) as stopped:
            robot.execute(MacroAction.TURN_AROUND)
        took = time.monotonic() - began
        # again on the next motion: a safety stop is not undone by the state coming back
        with pytest.raises(ChassisStateError):
            robot.execute(MacroAction.TURN_LEFT)
    message = str(stopped.value)
    assert message.startswith("the chassis state changed while BrainNav drove it: ")
    assert named in message and "zero velocity was sent" in message
    assert took < 1.0, "it waited for the stall detection: a mode problem read as a blockage"
    last = chassis.last_command
    assert last is not None and (last.linear, last.angular) == (0.0, 0.0)


def _when_turning(chassis: FakeChassis, then: Callable[[], None]) -> None:
    """Call ``then`` on a thread once the chassis is told to turn."""

    def watch() -> None:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            last = chassis.last_command
            if last is not None and last.angular:
                time.sleep(0.1)
                then()
                return
            time.sleep(0.005)

    threading.Thread(target=watch, daemon=True).start()


def _episode(out: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()]


def test_an_e_stop_mid_episode_ends_it_with_the_reason_not_an_obstacle(
        chassis: FakeChassis, tmp_path: Path) -> None:
    from brainnav.run.runner import RunOptions, run_episode

    out = tmp_path / "run"
    options = RunOptions(robot="limo", perception="blind", max_steps=25, out=out,
                         experience=False, reports=False,
                         extras={"robot": {"port": chassis.port, **FAST}})
    _when_turning(chassis, lambda: _estop(chassis))
    with pytest.raises(ChassisStateError, match="E-stopped"):
        run_episode("Find a blue trash can", options)
    records = _episode(out)
    errors = [r for r in records if r["type"] == "event" and r["kind"] == "error"]
    assert errors and "ChassisStateError" in errors[0]["message"]
    assert "E-stopped (vehicle state 0x01)" in errors[0]["message"]
    summary = records[-1]
    assert summary["type"] == "summary" and "E-stopped" in summary["reason"]
    motions = [m for r in records if r["type"] == "step" for m in r["motion"]]
    assert not any(m["collided"] for m in motions)  # never read as an obstacle
    last = chassis.last_command
    assert last is not None and (last.linear, last.angular) == (0.0, 0.0)
