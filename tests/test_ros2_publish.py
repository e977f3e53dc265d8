"""What ``brainnav sim serve --ros2`` publishes, seen from a separate plain rclpy process
(tests/ros2_probe.py): message types on the graph, frames, rates, camera_info for the 71 deg
camera, depth (16UC1 mm or 32FC1 m) that agrees with the simulator's, /clock with
--use-sim-time, and a tf tree that composes from odom to the camera's optical frames.

Each test runs on its own random ROS_DOMAIN_ID with discovery limited to localhost."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from brainnav.ros2.depth_image import depth_to_metres
from brainnav.ros2.messages import (
    IDENTITY,
    Transform,
    camera_intrinsics,
    compose,
    depth_image_data,
    rotate,
    yaw_of,
)
from ros2_fakes import stop_server

pytest.importorskip("rclpy")
pytest.importorskip("tf2_msgs.msg", reason="tf2_msgs: run tools/ros2/build_tf2_msgs.sh .venv")

WIDTH, HEIGHT = 160, 120
PROBE = Path(__file__).with_name("ros2_probe.py")
EXPECTED_TYPES = {
    "/odom": "nav_msgs/msg/Odometry",
    "/camera/color/image_raw": "sensor_msgs/msg/Image",
    "/camera/color/camera_info": "sensor_msgs/msg/CameraInfo",
    "/camera/depth/image_raw": "sensor_msgs/msg/Image",
    "/camera/depth/camera_info": "sensor_msgs/msg/CameraInfo",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/cmd_vel": "geometry_msgs/msg/Twist",
}


def _ros_env(domain: int) -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))


def _serve(domain: int, *flags: str) -> Iterator[subprocess.Popen[str]]:
    command = [sys.executable, "-m", "brainnav", "sim", "serve", "--ros2", "--scene", "lab",
               "--seed", "0", "--width", str(WIDTH), "--height", str(HEIGHT), *flags]
    process = subprocess.Popen(command, env=_ros_env(domain), text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    assert process.stdout is not None
    line = process.stdout.readline()  # "serving scene ..." once the node is up
    assert "serving scene" in line, line
    try:
        yield process
    finally:
        stop_server(process)


def _probe(domain: int) -> dict[str, Any]:
    done = subprocess.run([sys.executable, str(PROBE), "--duration", "4"], env=_ros_env(domain),
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    report: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return report


def _simulator_depth_centre() -> float:
    """The simulator's own depth at the image centre, at the served start pose."""
    from brainnav.scene.settings import SimConfig
    from brainnav.sim.world import SimWorld
    from brainnav.types import Direction

    with SimWorld("lab", SimConfig(width=WIDTH, height=HEIGHT, depth=True), seed=0) as world:
        view, _ = world.capture_view(Direction.FRONT)
    assert view.depth is not None
    # the median of the centre's 3 x 3 pixels, as the probe takes it: a centre pixel on an
    # edge would otherwise compare two surfaces after the robot's first settling millimetres
    row, col = HEIGHT // 2, WIDTH // 2
    return float(np.median(view.depth[row - 1:row + 2, col - 1:col + 2]))


def _chain(transforms: dict[str, Any], root: str, leaf: str) -> Transform:
    """root -> leaf, composed from the (parent>child) transforms the probe saw."""
    parents = {key.split(">")[1]: key.split(">")[0] for key in transforms}
    path = [leaf]
    while path[-1] != root:
        assert path[-1] in parents, f"no transform to {path[-1]!r} (from {root!r})"
        path.append(parents[path[-1]])
    total = IDENTITY
    for parent, child in zip(reversed(path), list(reversed(path))[1:], strict=False):
        translation, rotation = transforms[f"{parent}>{child}"][:2]
        total = compose(total, (tuple(translation), tuple(rotation)))  # type: ignore[arg-type]
    return total


@pytest.fixture(params=[("16UC1", True), ("32FC1", False)], ids=["16UC1-sim-time", "32FC1"])
def served(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch
           ) -> Iterator[tuple[str, bool, dict[str, Any]]]:
    encoding, sim_time = request.param
    from ros2_fakes import free_domain

    domain = free_domain(20, 99)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    flags = ["--depth-encoding", encoding, *(["--use-sim-time"] if sim_time else [])]
    for _ in _serve(domain, *flags):
        yield encoding, sim_time, _probe(domain)


def test_sim_serve_publishes_the_limo_topics_frames_and_tf(
        served: tuple[str, bool, dict[str, Any]]) -> None:
    encoding, sim_time, report = served
    # types, as the graph announces them
    for topic, kind in EXPECTED_TYPES.items():
        assert report["types"].get(topic) == [kind], topic
    topics = report["topics"]
    assert (topics["/clock"]["count"] > 0) is sim_time  # (the probe's subscription lists it)
    # frames (the Orbbec DaBai driver's names) and the images' shapes
    assert topics["odom"]["frames"] == ["odom"] and report["odom"]["child"] == "base_link"
    for stream in ("color", "depth"):
        frame = [f"camera_{stream}_optical_frame"]
        assert topics[f"/camera/{stream}/image_raw"]["frames"] == frame
        assert topics[f"/camera/{stream}/camera_info"]["frames"] == frame
    colour = report["images"]["/camera/color/image_raw"]
    depth = report["images"]["/camera/depth/image_raw"]
    assert (colour["encoding"], colour["width"], colour["height"]) == ("rgb8", WIDTH, HEIGHT)
    assert (depth["encoding"], depth["width"], depth["height"]) == (encoding, WIDTH, HEIGHT)
    assert depth["step"] == WIDTH * (2 if encoding == "16UC1" else 4)
    # registered: a depth image has the stamp of the colour image of the same picture (the
    # images are best effort, so a loaded machine may drop the odd one of either)
    shared = set(depth["stamps"]) & set(colour["stamps"])
    assert len(shared) >= 0.8 * len(depth["stamps"]) > 0
    # rates: odometry and tf each tick (50 Hz), camera, depth and infos each frame (10 Hz);
    # measured on a loaded machine, so only their order and the pairing are checked
    assert topics["odom"]["rate"] > 2 * topics["/camera/color/image_raw"]["rate"] > 4
    assert abs(topics["/tf"]["count"] - topics["odom"]["count"]) <= 2
    frames = topics["/camera/color/image_raw"]["count"]
    for other in ("/camera/color/camera_info", "/camera/depth/image_raw",
                  "/camera/depth/camera_info"):
        assert 0.8 * frames <= topics[other]["count"] <= 1.25 * frames + 1, other
    assert topics["/tf_static"]["count"] == 1  # latched, sent once
    if sim_time:  # the simulator's clock: from 0, rising, and the stamps follow it
        clock = report["clock"]
        assert topics["/clock"]["count"] > 10 and clock == sorted(clock)
        assert 0 < clock[-1] < 60 and abs(report["odom"]["stamp"] - clock[-1]) < 0.5
    else:
        assert report["odom"]["stamp"] > 1e9  # wall time
    # camera_info: the 71 deg field of view across the image, square pixels, no distortion
    for stream in ("color", "depth"):
        info = report["infos"][f"/camera/{stream}/camera_info"]
        fx, _, cx, _, fy, cy = info["k"][:6]
        assert math.degrees(2 * math.atan(WIDTH / 2 / fx)) == pytest.approx(71.0)
        assert fy == pytest.approx(fx) and (cx, cy) == ((WIDTH - 1) / 2, (HEIGHT - 1) / 2)
        assert info["p"][0] == fx and info["model"] == "plumb_bob"
    # tf composes odom -> optical frame: the camera's z looks where the base's x does, its y
    # points at the floor, 0.23 m up; the robot turned part way, so the yaw is not trivial
    yaw = yaw_of(SimpleNamespace(**dict(zip("xyzw", report["odom"]["orientation"],
                                            strict=True))))
    assert abs(yaw) > 0.2
    for stream in ("color", "depth"):
        translation, rotation = _chain(report["transforms"], "odom",
                                       f"camera_{stream}_optical_frame")
        position = report["odom"]["position"]
        assert translation == pytest.approx((position[0], position[1], 0.23), abs=1e-9)
        assert rotate(rotation, (0.0, 0.0, 1.0)) == pytest.approx(
            (math.cos(yaw), math.sin(yaw), 0.0), abs=1e-6)
        assert rotate(rotation, (0.0, 1.0, 0.0)) == pytest.approx((0.0, 0.0, -1.0), abs=1e-6)
        assert rotate(rotation, (1.0, 0.0, 0.0)) == pytest.approx(
            (math.sin(yaw), -math.cos(yaw), 0.0), abs=1e-6)  # image x: the robot's right
    # the depth at the image centre is the simulator's, within a centimetre
    assert report["depth_centre"] == pytest.approx(_simulator_depth_centre(), abs=0.01)


# ------------------------------------------------------------------- without ROS
@pytest.mark.parametrize("encoding", ["16UC1", "32FC1"])
def test_depth_image_data_round_trips_through_the_robots_reader(encoding: str) -> None:
    metres = np.array([[0.25, 1.0, np.inf], [np.nan, 4.0125, 70.0]], np.float32)
    data, step = depth_image_data(metres, encoding)
    message = SimpleNamespace(encoding=encoding, height=2, width=3, step=step, is_bigendian=0,
                              data=data)
    back = depth_to_metres(message)
    assert back[0, :2] == pytest.approx([0.25, 1.0], abs=5e-4)
    assert back[1, 1] == pytest.approx(4.0125, abs=5e-4)
    assert np.isnan(back[1, 0])  # no reading stays unknown
    if encoding == "16UC1":  # out of the 16-bit range: "no reading", never a wrong distance
        assert np.isnan(back[0, 2]) and np.isnan(back[1, 2])
    else:
        assert np.isinf(back[0, 2]) and back[1, 2] == pytest.approx(70.0)
    with pytest.raises(ValueError, match="depth encoding"):
        depth_image_data(metres, "mono8")


def test_intrinsics_and_transforms() -> None:
    fx, fy, cx, cy = camera_intrinsics(320, 240, 90.0)
    assert (fx, fy, cx, cy) == pytest.approx((160.0, 160.0, 159.5, 119.5))
    quarter: Transform = ((1.0, 0.0, 0.0), (0.0, 0.0, math.sin(math.pi / 4),
                                            math.cos(math.pi / 4)))  # 90 deg left
    translation, rotation = compose(quarter, ((1.0, 0.0, 0.5), IDENTITY[1]))
    assert translation == pytest.approx((1.0, 1.0, 0.5))
    assert rotate(rotation, (1.0, 0.0, 0.0)) == pytest.approx((0.0, 1.0, 0.0))


def test_static_tree_follows_the_orbbec_names() -> None:
    from brainnav.ros2.names import Names
    from brainnav.ros2.sim_tf import static_transforms

    names = Names(camera_name="front")
    assert (names.image, names.depth_info) == ("/front/color/image_raw",
                                               "/front/depth/camera_info")
    assert Names(image_topic="/rgb").image == "/rgb"
    tree = {(parent, child) for parent, child, _ in static_transforms(names, 0.3)}
    assert tree == {("base_link", "front_link"), ("front_link", "front_color_frame"),
                    ("front_color_frame", "front_color_optical_frame"),
                    ("front_link", "front_depth_frame"),
                    ("front_depth_frame", "front_depth_optical_frame")}
