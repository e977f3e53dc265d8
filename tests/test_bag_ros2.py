"""``--bag`` on the ROS 2 robot: its own topics as received (CDR unchanged) beside BrainNav's
decisions, against ``brainnav sim serve --ros2`` in another process."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("mcap_ros2")

from mcap.reader import make_reader

from test_ros2 import FAST, domain, server  # noqa: F401  (fixtures)

pytestmark = pytest.mark.slow  # ROS 2 nodes


def test_a_ros2_run_records_the_robots_topics_and_the_decisions(
        server: subprocess.Popen[str], tmp_path: Path,  # noqa: F811
        no_reports: list[str]) -> None:
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message

    out, bag = tmp_path / "run", tmp_path / "bag"
    done = subprocess.run([sys.executable, "-m", "brainnav", "run", "turn left and stop",
                           "--robot", "ros2", "--sim-topics", *FAST, "--out", str(out),
                           "--bag", str(bag), "--no-experience", "--json", *no_reports],
                          capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()
             if '"type":"step"' in line]
    counts: Counter[str] = Counter()
    types: dict[str, str] = {}
    odometry = b""
    with (bag / "bag_0.mcap").open("rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages():
            counts[channel.topic] += 1
            types[channel.topic] = schema.name if schema else "?"
            if channel.topic == "/odom":
                odometry = message.data
    # the robot's own topics, at their rates (odometry at 50 Hz, images at 20 Hz) ...
    assert types["/odom"] == "nav_msgs/msg/Odometry" and counts["/odom"] > 20
    assert types["/camera/color/image_raw"] == "sensor_msgs/msg/Image"
    assert counts["/camera/color/image_raw"] > 4
    assert types["/cmd_vel"] == "geometry_msgs/msg/Twist" and counts["/cmd_vel"] > 10
    assert counts["/brainnav_sim/ground_truth"] > 20
    # ... exactly as the simulator sent them, and BrainNav's own records, once per step
    assert deserialize_message(odometry, Odometry).child_frame_id == "base_link"
    assert counts["/brainnav/decision"] == counts["/brainnav/pose"] == len(steps)
    assert "/brainnav/views/front/compressed" in counts
