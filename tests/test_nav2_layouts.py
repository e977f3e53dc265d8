"""NavigateToPose per distribution: Humble's result (``std_msgs/Empty result``) and Jazzy's
(``error_code``, ``error_msg``), each built by ``brainnav.ros2.nav2_build --distro``; a
Humble-layout server completes a goal for a client set to ``nav2_distro = humble``, and a
client of the other layout is told which layout the server speaks instead of "no server".

One Python imports one nav2_msgs, so each layout runs in processes of its own environment."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest

from brainnav.ros2.nav2_action import (
    RESULT_HASHES,
    fill_result,
    layout_problem,
    result_fields,
    server_layouts,
)

HUMBLE_HASH = next(h for h, d in RESULT_HASHES.items() if d == "humble")
JAZZY_HASH = next(h for h, d in RESULT_HASHES.items() if d == "jazzy")


# ---------------------------------------------------------------- without ROS
class _Graph:
    """A node double whose graph has the get_result reply writers given."""

    def __init__(self, *writers: tuple[str, str]) -> None:
        self.writers = writers
        self.asked: list[str] = []

    def resolve_topic_name(self, name: str) -> str:
        return "/" + name.lstrip("/")

    def get_publishers_info_by_topic(self, topic: str, no_mangle: bool = False) -> list:
        self.asked.append(topic)
        return [SimpleNamespace(node_name=node, topic_type_hash=hash_,
                                topic_type="nav2_msgs::action::dds_::NavigateToPose_"
                                "GetResult_Response_") for node, hash_ in self.writers]


def _action(layout: str) -> SimpleNamespace:
    fields = ({"error_code": "uint16", "error_msg": "string"} if layout == "jazzy"
              else {"result": "std_msgs/Empty"})
    return SimpleNamespace(Result=SimpleNamespace(get_fields_and_field_types=lambda: fields))


def test_the_servers_layout_is_read_off_its_result_reply() -> None:
    graph = _Graph(("bt_navigator", HUMBLE_HASH), ("old_nav", "INVALID"))
    layouts = server_layouts(graph, "navigate_to_pose")
    assert graph.asked == ["rr/navigate_to_pose/_action/get_resultReply"]
    assert [(s.node, s.layout) for s in layouts] == [("bt_navigator", "humble"),
                                                     ("old_nav", "pre-iron")]
    problem = layout_problem(graph, "navigate_to_pose", _action("jazzy"))
    assert problem is not None
    assert "node 'bt_navigator' (the humble layout)" in problem
    assert "node 'old_nav' (no type hash: Humble or older" in problem
    assert "--nav2-distro humble" in problem and "nav2_build --distro humble" in problem
    # a Humble client is at home with both: nothing to say
    assert layout_problem(graph, "navigate_to_pose", _action("humble")) is None
    assert layout_problem(_Graph(("bt_navigator", JAZZY_HASH)), "navigate_to_pose",
                          _action("jazzy")) is None


def test_results_of_either_layout_read_and_fill() -> None:
    humble, jazzy = SimpleNamespace(result=None), SimpleNamespace(error_code=0, error_msg="")
    fill_result(humble, 9000, "blocked")
    fill_result(jazzy, 9000, "blocked")
    assert result_fields(humble) == (0, "") and not hasattr(humble, "error_code")
    assert result_fields(jazzy) == (9000, "blocked")


def test_the_robot_config_takes_the_distro_and_refuses_others() -> None:
    from brainnav.errors import InvalidValue
    from brainnav.ros2.robot_config import Ros2Config

    assert Ros2Config(nav2_distro="humble").nav2_distro == "humble"
    with pytest.raises(InvalidValue, match="nav2_distro is auto, humble or jazzy"):
        Ros2Config(nav2_distro="iron")  # type: ignore[arg-type]


# ------------------------------------------------------------------ with builds
pytest.importorskip("rclpy")

from test_ros2 import FAST  # noqa: E402  (the robot's own turns quick: its views' capture)


def _layout_env(distro: str) -> dict[str, str]:
    from brainnav.ros2.nav2_build import cached_build, environment_for

    if not (shutil.which("cmake") and shutil.which("cc")):
        pytest.skip("building nav2_msgs needs cmake and a C compiler")
    pytest.importorskip("catkin_pkg")
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "brainnav"
    env = environment_for(cached_build(cache, distro), dict(os.environ))
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", RERUN_ANALYTICS="off",
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    return env


@pytest.fixture(scope="module")
def layouts() -> dict[str, dict[str, str]]:
    from ros2_fakes import free_domain

    domain = str(free_domain(100, 232))  # both layouts' processes meet on it
    return {distro: {**_layout_env(distro), "ROS_DOMAIN_ID": domain}
            for distro in ("humble", "jazzy")}


#: In one layout's environment: the type's layout and our reply reader's type hash.
_OWN_HASH = """
import json, time, rclpy
from rclpy.action import ActionClient
from brainnav.ros2.nav2_action import import_navigate_to_pose, layout_of
kind = import_navigate_to_pose()
rclpy.init()
node = rclpy.create_node("hash_probe")
client = ActionClient(node, kind, "navigate_to_pose")
topic = "rr/navigate_to_pose/_action/get_resultReply"
for _ in range(200):
    own = node.get_subscriptions_info_by_topic(topic, no_mangle=True)
    if own:
        break
    time.sleep(0.02)
print(json.dumps({"layout": layout_of(kind), "hash": str(own[0].topic_type_hash)}))
"""


@pytest.mark.slow  # builds nav2_msgs (once, cached) and starts ROS 2 nodes
def test_each_build_has_its_layout_and_the_known_hash(
        layouts: dict[str, dict[str, str]]) -> None:
    for distro, env in layouts.items():
        done = subprocess.run([sys.executable, "-c", _OWN_HASH], env=env, capture_output=True,
                              text=True, timeout=120, check=False)
        assert done.returncode == 0, done.stderr[-2000:]
        seen = json.loads(done.stdout.strip().splitlines()[-1])
        assert seen["layout"] == distro
        assert RESULT_HASHES[seen["hash"]] == distro, seen


@pytest.mark.slow
def test_the_setting_refuses_a_build_of_the_other_layout(
        layouts: dict[str, dict[str, str]]) -> None:
    check = ("from brainnav.ros2.nav2_action import import_navigate_to_pose as i\n"
             "i('humble')\ni('jazzy')")
    done = subprocess.run([sys.executable, "-c", check], env=layouts["humble"],
                          capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode != 0
    assert "nav2_distro is jazzy, but the nav2_msgs this Python imports has the humble " \
           "layout" in done.stderr
    assert "nav2_build --distro jazzy" in done.stderr


@pytest.fixture(scope="module")
def nav2_server(layouts: dict[str, dict[str, str]]) -> Iterator[subprocess.Popen[str]]:
    """``brainnav sim serve --ros2 --nav2`` importing the Humble-layout build."""
    command = [sys.executable, "-m", "brainnav", "-v", "sim", "serve", "--ros2", "--nav2",
               "--scene", "lab", "--width", "160", "--height", "120", "--camera-rate", "20"]
    from ros2_fakes import die_with_parent, stop_server

    # killed with this process: a killed pytest never tears a module's fixture down, and a
    # server left behind would answer the goals of every later run on its domain
    process = subprocess.Popen(command, env=layouts["humble"], text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               preexec_fn=die_with_parent)
    assert process.stdout is not None
    line = process.stdout.readline()
    while line.startswith(("INFO ", "DEBUG ")):  # -v: the Nav2 server names its layout first
        line = process.stdout.readline()
    assert "serving scene" in line, line
    # it serves the whole module: read its log as it comes, or a full pipe stalls it
    threading.Thread(target=process.stdout.read, daemon=True).start()
    yield process
    stop_server(process)


def _run(out: Path, no_reports: list[str], *flags: str) -> list[str]:
    """The run: its views captured with quick turns of the robot's own (FAST), no reports
    (the tests read its log and its error)."""
    return [sys.executable, "-m", "brainnav", "run", "move forward and stop", "--robot", "ros2",
            "--sim-topics", "--motion", "nav2", "--out", str(out), "--no-experience", *FAST,
            *no_reports, *flags]


def test_a_humble_layout_server_completes_a_goal(nav2_server: subprocess.Popen[str],
                                                 layouts: dict[str, dict[str, str]],
                                                 tmp_path: Path, no_reports: list[str]) -> None:
    out = tmp_path / "run"
    done = subprocess.run([*_run(out, no_reports, "--nav2-distro", "humble"), "--json"],
                          env=layouts["humble"], capture_output=True, text=True, timeout=240,
                          check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()
             if '"type":"step"' in line]
    moves = [m for s in steps for m in s["motion"] if m["action"] != "stop"]
    assert [m["action"] for m in moves] == ["forward"]
    nav2 = moves[0]["nav2"]
    assert nav2["status"] == "succeeded" and nav2["feedback"] > 0
    assert (nav2["error_code"], nav2["error_msg"]) == (0, "")  # Humble's result has neither
    assert moves[0]["pose"]["y"] == pytest.approx(0.5, abs=0.03)


def test_a_client_of_the_other_layout_is_told_the_servers(nav2_server: subprocess.Popen[str],
                                                          layouts: dict[str, dict[str, str]],
                                                          tmp_path: Path) -> None:
    # no server of its layout answers: it is told so once nav2_server_timeout is out (5 s by
    # default; the server is long discovered by then, the run's first views taken)
    config = tmp_path / "run.toml"
    config.write_text("[run]\nreports = false\n[robot]\nnav2_server_timeout = 1.5\n",
                      encoding="utf-8")
    done = subprocess.run(_run(tmp_path / "run", ["--config", str(config)]),
                          env=layouts["jazzy"], capture_output=True, text=True, timeout=240,
                          check=False)
    assert done.returncode != 0
    message = " ".join(done.stderr.split())
    assert "a NavigateToPose server is on 'navigate_to_pose' but speaks another layout: node " \
           "'brainnav_sim' (the humble layout); this nav2_msgs has the jazzy layout" in message
    assert "--nav2-distro humble" in message
