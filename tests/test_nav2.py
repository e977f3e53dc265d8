"""``--motion nav2``: macro actions as Nav2 NavigateToPose goals, against the NavigateToPose
server of ``brainnav sim serve --ros2 --nav2`` in another process.

``nav2_msgs`` is not on PyPI; the tests build its NavigateToPose action once against the ROS 2
wheels (:mod:`brainnav.ros2.nav2_build`, cached under the user's cache folder) and run the
server and the robot in processes whose environment finds it.
"""

from __future__ import annotations

import json
import math
import os
import select
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from brainnav.ros2.messages import ros_from_pose
from brainnav.ros2.nav2 import map_goal, odom_goal, plan_goal
from brainnav.types import MacroAction, Pose


# ------------------------------------------------------------------------- the goals
def test_a_forward_goal_is_one_step_along_the_grid_heading() -> None:
    # a heading 3 degrees off the grid is aimed back at it, the step along it
    target = plan_goal(MacroAction.FORWARD, None, 0.5, Pose(1.0, 2.0, 3.0))
    assert (target.x, target.y, target.heading) == pytest.approx((1.0, 2.5, 0.0))
    left = plan_goal(MacroAction.TURN_LEFT, None, 0.5, Pose(0.0, 0.0, 0.0))
    assert (left.x, left.y, left.heading) == pytest.approx((0.0, 0.0, 270.0))
    back = plan_goal(MacroAction.BACKWARD, 0.2, 0.5, Pose(0.0, 0.0, 90.0))
    assert (back.x, back.y, back.heading) == pytest.approx((-0.2, 0.0, 90.0))
    # after a pipelined capture the robot faces the last view: the front given wins
    front = plan_goal(MacroAction.FORWARD, None, 0.5, Pose(0.0, 0.0, 270.0), front=0.0)
    assert (front.x, front.y, front.heading) == pytest.approx((0.0, 0.5, 0.0))


def test_odom_goals_are_rep103_in_the_raw_odometry_frame() -> None:
    # the robot connected at raw odometry (BrainNav axes) x 1, y 1, facing 90 (ROS: -y)
    origin = Pose(1.0, 1.0, 90.0)
    goal = odom_goal(Pose(0.0, 0.5, 0.0), origin)  # half a metre ahead of where it started
    x, y, yaw = ros_from_pose(Pose(1.5, 1.0, 90.0))
    assert (goal.frame, goal.x, goal.y, goal.yaw) == pytest.approx(("odom", x, y, yaw))


def test_map_goals_apply_the_move_to_the_map_pose() -> None:
    # odometry says: facing forward, a step ahead; the map says the robot is at (5, 2)
    # looking along +y (yaw 90 deg): the goal is half a metre further along +y
    goal = map_goal(Pose(0.0, 0.5, 90.0), Pose(0.0, 0.0, 0.0), (5.0, 2.0, math.pi / 2))
    assert (goal.x, goal.y) == pytest.approx((5.0, 2.5))
    assert goal.yaw == pytest.approx(0.0, abs=1e-9)  # and turned right by 90 deg


# --------------------------------------------------------------- against the server
pytest.importorskip("rclpy")

from test_ros2 import FAST  # noqa: E402  (the robot's own turns quick: its views' capture)


def _nav2_env(base: dict[str, str]) -> dict[str, str] | None:
    """An environment in which nav2_msgs imports: as it is, or with a cached build."""
    probe = [sys.executable, "-c", "import nav2_msgs.action"]
    if subprocess.run(probe, env=base, capture_output=True, check=False).returncode == 0:
        return base
    from brainnav.ros2.nav2_build import cached_build, environment_for

    if not (shutil.which("cmake") and shutil.which("cc")):
        return None
    try:
        import catkin_pkg  # noqa: F401
    except ImportError:
        return None
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "brainnav"
    return environment_for(cached_build(cache), base)


@pytest.fixture(scope="module")
def nav2_env() -> dict[str, str]:
    env = _nav2_env(dict(os.environ))
    if env is None:
        pytest.skip("nav2_msgs is not importable and cannot be built (cmake, a C compiler "
                    "and the nav2 extra)")
    from ros2_fakes import free_domain

    env.update(ROS_DOMAIN_ID=str(free_domain(100, 232)),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"), RERUN_ANALYTICS="off")
    return env


class Served:
    """The module's ``brainnav sim serve --ros2 --nav2`` and what it has said so far.

    One server for the module's runs (each run's own start-up is the point, not the
    server's): each test reads the log from where it began. Its output is read without a
    thread: a goal's lines are written before its result goes out, so what a run made the
    server say is in the pipe by the time the run has ended, and :meth:`log` takes all there
    is without waiting."""

    def __init__(self, process: subprocess.Popen[bytes]) -> None:
        self.process = process
        self.said = ""

    def log(self) -> str:
        assert self.process.stdout is not None
        fd = self.process.stdout.fileno()
        while select.select([fd], [], [], 0)[0]:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            self.said += chunk.decode(errors="replace")
        return self.said

    def wait_for(self, text: str, since: int, timeout: float = 60.0) -> str:
        """The log from ``since`` once it holds ``text``."""
        deadline = time.monotonic() + timeout
        while text not in (said := self.log()[since:]):
            assert self.process.poll() is None, f"the server ended: {said}"
            assert time.monotonic() < deadline, f"no {text!r} from the server: {said}"
            time.sleep(0.02)
        return said


@pytest.fixture(scope="module")
def nav2_server(nav2_env: dict[str, str]) -> Iterator[Served]:
    command = [sys.executable, "-m", "brainnav", "-v", "sim", "serve", "--ros2", "--nav2",
               "--scene", "lab", "--width", "160", "--height", "120", "--camera-rate", "20"]
    from ros2_fakes import die_with_parent, stop_server

    # unbuffered: the start-up lines are read one by one, the rest by Served.log
    process = subprocess.Popen(command, env=nav2_env, bufsize=0, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, preexec_fn=die_with_parent)
    assert process.stdout is not None
    line = process.stdout.readline().decode()
    while line.startswith(("INFO ", "DEBUG ")):  # -v: the Nav2 server names its layout first
        line = process.stdout.readline().decode()
    assert "serving scene" in line, line
    yield Served(process)
    stop_server(process)


def _run(instruction: str, out: Path, no_reports: list[str]) -> list[str]:
    """The run: the goals are Nav2's (at the server's own speeds); the turns that capture the
    views are the robot's, quick (FAST), and the reports are left out (the tests read the
    episode log)."""
    return [sys.executable, "-m", "brainnav", "run", instruction, "--robot", "ros2",
            "--sim-topics", "--motion", "nav2", "--out", str(out), "--no-experience", *FAST,
            *no_reports]


@pytest.mark.parametrize("frame", ["odom", "map"])
def test_each_macro_move_is_a_goal_that_reaches_the_next_place(
        nav2_server: Served, nav2_env: dict[str, str], tmp_path: Path, frame: str,
        no_reports: list[str]) -> None:
    out = tmp_path / "run"
    since = len(nav2_server.log())
    done = subprocess.run([*_run("move forward, turn left, move forward and stop", out,
                                 no_reports),
                           "--nav2-frame", frame, "--json"], env=nav2_env,
                          capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()
             if '"type":"step"' in line]
    moves = [m for s in steps for m in s["motion"] if m["action"] != "stop"]
    assert [m["action"] for m in moves] == ["forward", "turn_left", "forward"]
    for move in moves:
        nav2 = move["nav2"]
        assert nav2["status"] == "succeeded" and nav2["frame"] == frame
        assert nav2["feedback"] > 0 and nav2["distance_remaining"] is not None
        assert nav2["recoveries"] == 0 and not move["collided"]
    # the places reached: half a metre ahead, then half a metre to the left (odometry)
    # (each goal starts from the place the last one reached: the tolerances do not add up)
    first, last = moves[0]["pose"], moves[-1]["pose"]
    assert (first["x"], first["y"]) == pytest.approx((0.0, 0.5), abs=0.03)
    assert (last["x"], last["y"]) == pytest.approx((-0.5, 0.5), abs=0.03)
    assert abs(((last["heading"] - 270.0 + 180.0) % 360.0) - 180.0) < 3.0
    log = nav2_server.log()[since:]  # (the run has ended: all it caused is in the pipe)
    assert log.count("NavigateToPose goal succeeded") == 3, log


def test_ctrl_c_cancels_the_goal_in_flight(nav2_server: Served, nav2_env: dict[str, str],
                                           tmp_path: Path, no_reports: list[str]) -> None:
    out = tmp_path / "run"
    bag = tmp_path / "bag"
    since = len(nav2_server.log())
    run = subprocess.Popen([*_run("go forward 3 metres", out, no_reports), "--bag", str(bag)],
                           env=nav2_env, text=True, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT)
    # wait until the server has a goal being driven, then press Ctrl-C in the run
    try:
        nav2_server.wait_for("NavigateToPose goal in odom", since, timeout=120)
    finally:
        run.send_signal(signal.SIGINT)
        output, _ = run.communicate(timeout=60)
    assert run.returncode == 130, output
    assert "cancelled the Nav2 goal (interrupted)" in output, output
    # the server ends the goal at its next control tick after the cancel request
    log = nav2_server.wait_for("NavigateToPose goal canceled", since, timeout=20)
    assert "NavigateToPose goal succeeded" not in log.split("goal canceled")[-1]
    # the interrupted run's bag was closed: readable, with its summary index and metadata
    pytest.importorskip("mcap_ros2")
    from brainnav.ros2.bag.bag_reader import summarise

    assert summarise(bag).counts()["/brainnav/episode"] == 1
    assert (bag / "metadata.yaml").exists()
