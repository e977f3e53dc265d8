"""The ROS 2 robot against ``brainnav sim serve --ros2`` in another process.

Each test runs on its own random ROS_DOMAIN_ID with discovery limited to localhost, so
parallel runs and other ROS users on the machine do not cross-talk.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from brainnav.errors import RobotConnectionError
from brainnav.interfaces import Capability, observed_capabilities
from brainnav.ros2.messages import (
    enu_yaw,
    image_to_rgb,
    pose_from_ros,
    ros_from_pose,
    scene_pose_from_enu,
    set_yaw,
    truth_from_json,
    truth_to_json,
    yaw_of,
)
from brainnav.types import MacroAction, ObjectSighting, Pose, ViewTruth
from ros2_fakes import stop_server

pytest.importorskip("rclpy")

SERVE = [sys.executable, "-m", "brainnav", "sim", "serve", "--ros2", "--width", "160",
         "--height", "120", "--camera-rate", "20"]
FAST = ["--angular-speed", "2.5", "--max-angular", "3", "--linear-speed", "0.8",
        "--max-linear", "1"]
FAST_CONFIG = {"angular_speed": 2.5, "max_angular": 3.0, "linear_speed": 0.8,
               "max_linear": 1.0}


def _ros_env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    return env


@pytest.fixture
def domain(monkeypatch: pytest.MonkeyPatch) -> int:
    from ros2_fakes import free_domain

    number = free_domain(20, 99)  # one no participant here uses (another run's server)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(number))
    return number


@pytest.fixture
def server(domain: int) -> Iterator[subprocess.Popen[str]]:
    process = subprocess.Popen([*SERVE, "--scene", "lab"], env=_ros_env(domain), text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    assert process.stdout is not None
    line = process.stdout.readline()  # "serving scene ..." once the node is up
    assert "serving scene" in line, line
    yield process
    stop_server(process)


# ------------------------------------------------------------------------- conversions
def test_odometry_frames_round_trip() -> None:
    # ROS: x forward, y left, yaw CCW; BrainNav: x right, y forward, heading clockwise
    assert pose_from_ros(1.0, 0.0, 0.0) == Pose(0.0, 1.0, 0.0)
    left = pose_from_ros(0.0, 1.0, math.pi / 2)
    assert (left.x, left.y, left.heading) == pytest.approx((-1.0, 0.0, 270.0))
    pose = Pose(0.3, -1.2, 75.0)
    back = pose_from_ros(*ros_from_pose(pose))
    assert (back.x, back.y, back.heading) == pytest.approx((pose.x, pose.y, pose.heading))
    east = scene_pose_from_enu(2.0, 3.0, 0.0)  # yaw 0 in ENU looks east = heading 90
    assert (east.x, east.y, east.heading) == pytest.approx((2.0, 3.0, 90.0))
    scene = Pose(1.0, -2.0, 200.0)
    quaternion = SimpleNamespace()
    set_yaw(quaternion, enu_yaw(scene))  # what the server publishes, as the robot reads it
    again = scene_pose_from_enu(scene.x, scene.y, yaw_of(quaternion))
    assert again.heading == pytest.approx(scene.heading)


def test_the_truth_of_an_image_round_trips_through_json() -> None:
    truth = ViewTruth(objects=(ObjectSighting("bin", "trash_can", "blue", None, 1.5, -12.0,
                                              0.8),), free_distance=float("inf"))
    stamp, back = truth_from_json(truth_to_json((12, 345), truth))
    assert stamp == (12, 345)
    assert back.objects == truth.objects and back.free_distance == truth.free_distance


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8", "rgba8", "mono8"])
def test_image_conversion_handles_encodings_and_row_padding(encoding: str) -> None:
    rgb = np.arange(4 * 3 * 3, dtype=np.uint8).reshape(4, 3, 3)
    if encoding == "rgb8":
        pixels = rgb
    elif encoding == "bgr8":
        pixels = rgb[:, :, ::-1]
    elif encoding == "rgba8":
        pixels = np.concatenate([rgb, np.full((4, 3, 1), 255, np.uint8)], axis=2)
    else:
        pixels = rgb[:, :, :1]
    step = pixels.shape[1] * pixels.shape[2] + 2  # two bytes of padding per row
    rows = np.zeros((4, step), np.uint8)
    rows[:, : step - 2] = pixels.reshape(4, -1)
    message = SimpleNamespace(encoding=encoding, height=4, width=3, step=step,
                              data=rows.tobytes())
    out = image_to_rgb(message)
    expected = np.repeat(rgb[:, :, :1], 3, axis=2) if encoding == "mono8" else rgb
    assert out.shape == (4, 3, 3) and np.array_equal(out, expected)
    with pytest.raises(RobotConnectionError, match="unsupported image encoding"):
        image_to_rgb(SimpleNamespace(**{**message.__dict__, "encoding": "yuv422"}))


# ------------------------------------------------------------------ velocity integration
@pytest.mark.slow  # a MuJoCo world
def test_sim_world_drive_integrates_velocity_with_collisions(box_room) -> None:  # type: ignore[no-untyped-def]
    from brainnav.scene.settings import SimConfig
    from brainnav.sim.world import SimWorld

    with SimWorld(box_room, SimConfig(width=32, height=24)) as world:
        for _ in range(25):  # 0.5 m/s for 0.5 s, north
            assert world.drive(0.5, 0.0, 0.02) is None
        assert world.true_pose.y == pytest.approx(0.25, abs=1e-6)
        for _ in range(50):  # -pi/2 rad/s (clockwise) for 1 s: a right turn
            world.drive(0.0, -math.pi / 2, 0.02)
        assert world.true_pose.heading == pytest.approx(90.0, abs=1e-6)
        assert world.odometry.heading == pytest.approx(90.0, abs=1e-6)
        world.drive(0.0, 0.0, 0.5)
        assert world.time == pytest.approx(2.0)
        for _ in range(50):  # back to north, facing the box 1.2 m ahead of the start
            world.drive(0.0, math.pi / 2, 0.02)
        hits = {world.drive(0.5, 0.0, 0.02) for _ in range(200)}
        assert "box" in hits
        assert 0.5 < world.true_pose.y < 1.2  # stopped in front of it
        assert world.odometry.y == pytest.approx(world.true_pose.y, abs=1e-6)


# --------------------------------------------------------------------------- end to end
#: A lab task of 4 steps (paper-1, the blue trash can, takes 9: each step a turn through the
#: four views in real time): found by the sightings the server sends, judged by both.
LAB_TASK = "paper-4"


def test_run_a_lab_task_over_ros2_reaches_the_goal(server: subprocess.Popen[str],
                                                   domain: int, tmp_path: Path,
                                                   no_reports: list[str]) -> None:
    from brainnav.ros2.ros2_robot import Ros2Robot  # noqa: F401  (rclpy importable)
    from brainnav.scene.layout import resolve
    from brainnav.scene.loader import load_scene
    from brainnav.tasks.goals import judge
    from brainnav.tasks.task import builtin_task, resolve_goals

    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, "-m", "brainnav", "run", "--robot", "ros2", "--sim-topics",
         "--task", LAB_TASK, "--no-experience", "--memory", str(tmp_path / "memory.db"),
         "--out", str(out), "--json", *FAST, *no_reports],
        env=_ros_env(domain), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert summary["stopped"] and summary["collisions"] == 0
    records = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()]
    positions = [(records[0]["start_true_pose"]["x"], records[0]["start_true_pose"]["y"])]
    actions = []
    for record in records:
        for motion in record.get("motion") or []:
            if motion["true_pose"] is None:  # the motion unit's own stop record
                continue
            positions.append((motion["true_pose"]["x"], motion["true_pose"]["y"]))
            actions.append(motion["action"])
    goals = resolve_goals(builtin_task(LAB_TASK), resolve(load_scene("lab")))
    outcome = judge(goals, positions, stopped=True, actions=actions)
    assert outcome.success, f"stopped {outcome.navigation_error:.2f} m from the goal"
    assert summary["success"], summary  # the runner judged it too, from the robot's layout


def test_silent_odometry_stops_and_raises(server: subprocess.Popen[str], domain: int) -> None:
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot

    with Ros2Robot(Ros2Config(sim=True, domain_id=domain, topic_timeout=0.5,
                              **FAST_CONFIG)) as robot:
        assert robot.scene_name == "lab"
        assert robot.layout is not None and robot.layout.spec.name == "lab"
        truth = robot.ground_truth()
        assert truth is not None and truth.heading == pytest.approx(0.0, abs=1e-3)
        assert robot.provides == frozenset({Capability.RGB, Capability.SIM_TRUTH})
        observation = robot.capture()
        assert observation.view(0).rgb.shape == (120, 160, 3)  # type: ignore[arg-type]
        # the simulator's truth about each image, apart from the views
        assert observation.truth is not None and len(observation.truth.views) == 4
        assert any(t.objects for t in observation.truth.views)
        assert observed_capabilities(observation) == robot.provides
        server.send_signal(signal.SIGINT)  # the robot's driver dies
        server.wait(timeout=10)
        begin = time.monotonic()
        with pytest.raises(RobotConnectionError, match="went silent"):
            robot.execute(MacroAction.FORWARD)
        assert time.monotonic() - begin < 3.0
        assert robot.guard.last_command == (0.0, 0.0)


@pytest.mark.slow  # ROS 2 nodes
def test_no_robot_is_a_clear_connection_error(domain: int) -> None:
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot

    with pytest.raises(RobotConnectionError, match="no odometry on 'odom'"):
        Ros2Robot(Ros2Config(domain_id=domain, connect_timeout=1.0)).connect()


def test_a_real_robot_observation_carries_no_truth(server: subprocess.Popen[str],
                                                   domain: int) -> None:
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot

    # without --sim-topics the served simulator is just a robot with a camera
    with Ros2Robot(Ros2Config(domain_id=domain, topic_timeout=0.5, **FAST_CONFIG)) as robot:
        assert robot.provides == frozenset({Capability.RGB}) == Ros2Robot.provides
        observation = robot.capture()
        assert observation.truth is None
        assert observed_capabilities(observation) == robot.provides


def test_building_the_robot_opens_nothing() -> None:
    from brainnav.ros2.ros2_robot import Ros2Config, Ros2Robot

    robot = Ros2Robot(Ros2Config(sim=True))
    assert robot.provides == frozenset({Capability.RGB, Capability.SIM_TRUTH})
    with pytest.raises(RobotConnectionError, match="not connected"):
        robot.command(0.1, 0.0)
    robot.stop()  # safe at any time
    robot.close()
    with pytest.raises(RobotConnectionError, match="closed"):
        robot.connect()
